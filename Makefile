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
# CI and `make test` execute every chapter afresh (execute_notebooks: force, in a generated
# _config.ci.yml beside _config.yml so that its relative paths still hold); a plain `make book`
# lets jupyter-cache skip unchanged chapters.
# `make test` sets FORCE=1 too: the chapters it checks (tests/book) must have been executed by
# this very build, not restored from jupyter-cache (whose restored notebooks carry no outputs).
ifeq ($(CI),true)
FORCE := 1
endif
# SOLUTIONS=0 (`make book SOLUTIONS=0`, `make pdf SOLUTIONS=0`): the book without the exercises'
# worked solutions, for handing out (sphinx-exercise's hide_solutions; book/_ext/solutions.py
# makes it hide the gated solutions too). Their cells still run, so the answers are checked.
CONFIG_OPTS := $(if $(filter 1,$(FORCE)),--force) $(if $(filter 0,$(SOLUTIONS)),--no-solutions)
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
	touch $(STAMP)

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
	@if [ -f _build/.src-stamp ] && [ -n "$$(find src book/_ext -name '*.py' -newer _build/.src-stamp | head -1)" ]; then \
		echo "src/ changed since the last build: re-executing every chapter"; \
		rm -rf _build/.jupyter_cache _build/.doctrees _build/jupyter_execute; fi
	$(if $(JB_CONFIG),$(BIN)/python tools/book_config.py $(CONFIG_OPTS) > _config.ci.yml)
endef

book: install vendor
	$(FRESH_CACHE)
	$(BUILD_ENV) $(BIN)/jupyter-book build . $(JB_FLAGS) $(JB_CONFIG)
	@touch _build/.src-stamp
	@echo
	@echo "The book is at: file://$(CURDIR)/_build/html/index.html"

# The PDF edition: the whole book through LaTeX with xelatex (jupyter-book's pdflatex builder;
# book/_ext/latex_numbers.py writes the thesis' numbers into the LaTeX), then its check
# (tools/check_pdf.py). After `make book` it reuses the executed notebooks from jupyter-cache
# (about 2 minutes: Sphinx's LaTeX writer and three xelatex runs); from scratch, or with
# FORCE=1 (CI), it executes every chapter as `make book` does (about 3 minutes more).
# html_extra_path's _build/vendor only matters for HTML; an empty one keeps -W quiet.
pdf: install
	$(FRESH_CACHE)
	@mkdir -p _build/vendor
	@date +%s > _build/.pdf-start
	$(BUILD_ENV) $(BIN)/jupyter-book build . --builder pdflatex $(JB_FLAGS) $(JB_CONFIG)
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

# nbval executes the chapters itself (no book build needed): for a chapter just edited
nbval: install
	$(BIN)/python -m pytest --nbval-lax -p no:cacheprovider book exercises -q

site: $(STAMP)
	bash tools/ensure_chromium.sh
	$(BIN)/python -m pytest tests/site -q

# Everything: the book build (-W, zero warnings; it executes every chapter once), then one pytest
# run over the unit and property tests, the build's executed chapters cell by cell
# (tests/book: no cell raised, so every assert held), JupyterLab on two chapters (tests/lab)
# and the built site. Prints its time.
test: install
	@date +%s > .test-start
	$(MAKE) book FORCE=1
	bash tools/ensure_chromium.sh
	@if [ -x ../shared/tools/thesis-coverage ]; then ../shared/tools/thesis-coverage . ; fi
	$(BIN)/python -m pytest tests -p no:cacheprovider
	@echo "make test took $$(( $$(date +%s) - $$(cat .test-start) )) s"; rm -f .test-start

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
