# worldmodel: the book and its checks. `make book` and `make test` work on a fresh machine.
SHELL := /bin/bash
.DEFAULT_GOAL := help

PYTHON  ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed
# one thread per BLAS: builds and tests are deterministic and do not oversubscribe 2 cores
export OMP_NUM_THREADS := 1
export OPENBLAS_NUM_THREADS := 1
export MKL_NUM_THREADS := 1
export PYDEVD_DISABLE_FILE_VALIDATION := 1
# the chapters' kernels know they run for the book build (worldmodel.book.progress shows no
# progress bars there: the site has no use for them)
BUILD_ENV := WORLDMODEL_BOOK_BUILD=1
# the chapters' kernel "python3" is the one installed into .venv (it wins over user kernels)
export JUPYTER_PATH := $(CURDIR)/$(VENV)/share/jupyter
# NB: never export MPLBACKEND here - the kernels inherit it and figures vanish.

JB_FLAGS := -W -n --keep-going
# Every chapter is executed once per change: tools/execute_chapters.py runs the notebooks the
# build's jupyter-cache (_build/.jupyter_cache) does not hold yet, two at a time (one kernel per
# core), and the build (`execute_notebooks: cache`) then takes them all from the cache, as the
# PDF build after it does. FORCE=1 (`make test`) empties the cache, the doctrees and
# _build/jupyter_execute first: every chapter is executed afresh by this build, and the
# notebooks tests/book checks are this build's.
CONFIG_OPTS := $(if $(filter 0,$(SOLUTIONS)),--no-solutions)
ifneq ($(strip $(CONFIG_OPTS)),)
JB_CONFIG := --config _config.ci.yml
endif

.PHONY: help install book pdf pdf-check test unit nbval site lab lab-reset figures vendor clean coverage bench bench-record

help:
	@echo "make book     build the HTML book into _build/html (creates .venv, installs)"
	@echo "make pdf      build the PDF edition _build/latex/worldmodel.pdf and check it"
	@echo "              (LaTeX, xelatex: needs the Debian packages listed in README.md)"
	@echo "              SOLUTIONS=0 with book or pdf: without the exercises' solutions"
	@echo "make test     book build, unit/property tests, executed chapters, site and Lab tests"
	@echo "make lab      JupyterLab on a working copy of the chapters (prints the URL)"
	@echo "make lab-reset  start the working copy over from the book (old one: notebooks.bak/)"
	@echo "make figures  regenerate figures/ from the package"
	@echo "make bench    run the benchmarks (on demand; prints tables and ratios)"
	@echo "make bench-record  chapter 5's full studies, recorded in benchmarks/results/"
	@echo "make clean    remove _build"

$(STAMP): requirements.txt pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet -r requirements.txt
	$(KERNELS)
	touch $(STAMP)

# both locators' numba kernels compiled into numba's cache (next to the modules) before any
# notebook or test runs, so that no chapter pays, or prints, the compile (about 110 s, once per
# machine and whenever a kernel module changed; a few seconds to load when cached)
KERNELS = $(BIN)/python -m worldmodel.simulation.harness

# The chapters' kernel: kernelspec "python3" in .venv under this name, which the chapters'
# headers carry too (so JupyterLab changes nothing in a chapter when its kernel starts).
# Registered again whenever kernel.json lacks the name: a reinstall of ipykernel puts back its
# own ("Python 3 (ipykernel)").
KERNEL_DISPLAY_NAME := Python 3 (worldmodel)
KERNEL_JSON := $(VENV)/share/jupyter/kernels/python3/kernel.json

# The kernel loads ipywidgets as an IPython extension when it starts: JupyterLab's widget
# manager opens its "jupyter.widget.control" comm as soon as it connects, and a kernel that has
# not imported ipywidgets yet logs "No such comm target registered" for it.
KERNEL_EXTENSION := --IPKernelApp.extensions=ipywidgets

install: $(STAMP)
	@grep -qF '"display_name": "$(KERNEL_DISPLAY_NAME)"' $(KERNEL_JSON) 2> /dev/null && \
	grep -qF -- '"$(KERNEL_EXTENSION)"' $(KERNEL_JSON) || { \
		$(BIN)/python -m ipykernel install --sys-prefix --name python3 \
			--display-name "$(KERNEL_DISPLAY_NAME)" > /dev/null && \
		$(BIN)/python -c 'import json, sys; p = sys.argv[1]; k = json.load(open(p)); \
			k["argv"].append(sys.argv[2]); json.dump(k, open(p, "w"), indent=1)' \
			$(KERNEL_JSON) "$(KERNEL_EXTENSION)"; }

vendor: $(STAMP)
	bash tools/vendor_web.sh _build/vendor

# jupyter-cache keys on the notebooks only: when the package changed, execute afresh
define FRESH_CACHE
	@mkdir -p _build
	@if [ "$(FORCE)" = 1 ]; then echo "FORCE=1: executing every chapter afresh"; \
		rm -rf _build/.jupyter_cache _build/.doctrees _build/jupyter_execute; \
	elif [ -f _build/.src-stamp ] && [ -n "$$(find src book/_ext -name '*.py' -newer _build/.src-stamp | head -1)" ]; then \
		echo "src/ changed since the last build: re-executing every chapter"; \
		rm -rf _build/.jupyter_cache _build/.doctrees _build/jupyter_execute; fi
	$(if $(JB_CONFIG),$(BIN)/python tools/book_config.py $(CONFIG_OPTS) > _config.ci.yml)
	$(BUILD_ENV) $(KERNELS)
	$(BUILD_ENV) $(BIN)/python tools/execute_chapters.py
endef

# the build, its log in _build/<name>.log, and how many notebooks it executed itself (after
# tools/execute_chapters.py, none: a chapter that failed there is executed and reported here);
# then the executed notebooks from the cache into _build/jupyter_execute (myst-nb writes them
# there without the outputs it took from the cache)
define JB_BUILD
	set -o pipefail; $(BUILD_ENV) $(BIN)/jupyter-book build . $(1) $(JB_FLAGS) $(JB_CONFIG) \
		2>&1 | tee _build/$(2).log
	@echo "$(2): the build executed $$(grep -c 'Executed notebook' _build/$(2).log) notebooks," \
		"took $$(grep -c 'Using cached notebook' _build/$(2).log) from jupyter-cache"
	$(BIN)/python tools/execute_chapters.py --export
endef

book: install vendor
	$(FRESH_CACHE)
	$(call JB_BUILD,,book-build)
	@touch _build/.src-stamp
	@echo
	@echo "The book is at: file://$(CURDIR)/_build/html/index.html"

# The PDF edition: the whole book through LaTeX with xelatex (jupyter-book's pdflatex builder;
# book/_ext/latex_numbers.py writes the thesis' numbers into the LaTeX), then its check
# (tools/check_pdf.py). After `make book` or `make test` it reuses the executed notebooks from
# jupyter-cache (about 2 minutes: Sphinx's LaTeX writer and three xelatex runs); from scratch it
# executes every chapter first as `make book` does.
# html_extra_path's _build/vendor only matters for HTML; an empty one keeps -W quiet.
pdf: install
	$(FRESH_CACHE)
	@mkdir -p _build/vendor
	@date +%s > _build/.pdf-start
	$(call JB_BUILD,--builder pdflatex,pdf-build)
	@touch _build/.src-stamp
	@echo "make pdf took $$(( $$(date +%s) - $$(cat _build/.pdf-start) )) s"; rm -f _build/.pdf-start
	$(MAKE) pdf-check

# the PDF's numbers, captions, references and page count (pdftotext; see tools/check_pdf.py)
pdf-check: $(STAMP)
	$(BIN)/python tools/check_pdf.py _build/latex

bench: $(STAMP)
	for b in benchmarks/bench_*.py; do echo "== $$b"; $(BIN)/python $$b || exit 1; done

# chapter 5's full studies, also written to benchmarks/results/ (which the chapter shows)
bench-record: $(STAMP)
	for b in codac inconsistency parameters; do echo "== $$b"; \
	  $(BIN)/python benchmarks/bench_$$b.py --record || exit 1; done

unit: $(STAMP)
	$(BIN)/python -m pytest tests/unit -q

# nbval reruns every chapter once, as a student does in JupyterLab: each page's working-copy
# notebook (the one `make lab` opens) with the last build's outputs stored in it, cell by cell in
# a fresh kernel, and compares each cell's text outputs -- printed results, glued numbers -- with
# the build's. tools/nbval_notebooks.py writes them to _build/nbval, with a check cell after
# every Markdown cell with inline values (JupyterLab's text against the site's) and every figure
# cell once more at the end (the same outputs after Run All); cells tagged `timing` run
# unchecked; tools/nbval_sanitize.cfg masks memory addresses and reads a PNG as the word PNG
# (a figure is compared by its presence, not its pixels). Two notebooks at a time.
NBVAL = $(BUILD_ENV) $(BIN)/python -m pytest --nbval _build/nbval -n 2 --dist loadfile \
	--nbval-sanitize-with tools/nbval_sanitize.cfg --nbval-cell-timeout 300 -p no:cacheprovider -q
nbval: install
	$(BIN)/python tools/nbval_notebooks.py
	$(NBVAL)

site: $(STAMP)
	bash tools/ensure_chromium.sh
	$(BIN)/python -m pytest tests/site -q

# Everything: the book build (-W, zero warnings; it executes every chapter once), then the unit
# and property tests and the installed package on both cores (pytest-xdist, -n 2), then one
# pytest run in order over the build's executed chapters (tests/book: no cell raised, so every
# assert held), JupyterLab on two chapters (tests/lab), the chapters' working-copy notebooks
# without a kernel (tests/notebooks: every figure in its cell, every check cell in place) and
# the built site, and last nbval: the one rerun of every chapter. Prints its time.
test: install
	@date +%s > .test-start
	$(MAKE) book FORCE=1
	bash tools/ensure_chromium.sh
	@if [ -x ../shared/tools/thesis-coverage ]; then ../shared/tools/thesis-coverage . ; fi
	@rc=0; \
	$(BIN)/python -m pytest tests/unit tests/package -p no:cacheprovider -n 2 --durations=25 || rc=1; \
	$(BIN)/python -m pytest tests/book tests/lab tests/notebooks tests/site -p no:cacheprovider \
		--durations=15 || rc=1; \
	$(BIN)/python tools/nbval_notebooks.py && $(NBVAL) || rc=1; \
	echo "make test took $$(( $$(date +%s) - $$(cat .test-start) )) s"; rm -f .test-start; exit $$rc

# JupyterLab on the chapters (the settings in lab/; tests/lab starts it the same way): it
# serves the working copy notebooks/ (ignored by git), brought up to date from the book first;
# notebooks a student edited are kept. `make lab-reset` moves the copy to notebooks.bak/ and
# writes it afresh from the book.
lab: install
	bash tools/lab.sh

lab-reset: $(STAMP)
	$(BIN)/python tools/lab_notebooks.py reset

figures: $(STAMP)
	$(BIN)/python tools/make_figures.py figures

coverage:
	../shared/tools/thesis-coverage --missing .

clean:
	rm -rf _build
