/* widgets-shim.js - lets the vendored @jupyter-widgets/html-manager run offline next to
 * MathJax 3.
 *
 * Loaded after require.js and before html-manager/dist/embed-amd.js (see nb_ipywidgets_js in
 * _config.yml); tools/vendor_web.sh copies it to /vendor/widgets-shim.js. It must not live in
 * a `_static` folder: Jupyter Book would inject it into every page.
 *
 * 1. Asset URLs. embed-amd.js defines its bundles as *named* AMD modules
 *    ("@jupyter-widgets/base", ".../controls", ".../html-manager/dist/libembed-amd", ...) and
 *    every bundle sets its webpack public path - the folder its fonts and other assets are
 *    loaded from - to the folder of its own `module.uri`. require.js derives that uri from
 *    the module name and its baseUrl (the page's folder), so without help the fonts would be
 *    requested from e.g. book/@jupyter-widgets/.... We map each bundled module name onto the
 *    vendored dist/ folder (found from this script's own URL, so the site works under any
 *    prefix), and also set window.__jupyter_widgets_assets_path__, html-manager's override.
 *    Nothing is fetched for these names: embed-amd.js itself defines them.
 *
 * 2. MathJax. The widgets call `MathJax.Hub.Queue(["Typeset", MathJax.Hub, el])` (MathJax 2)
 *    whenever window.MathJax exists; the book serves MathJax 3 (sphinx-mathjax-offline), which
 *    has no Hub, so rendering a widget would throw. We give the MathJax 3 object a small,
 *    non-enumerable `Hub` whose Queue() typesets through MathJax 3's typesetPromise(),
 *    serialised on MathJax.startup.promise. It is installed once the MathJax 3 object exists
 *    (its script is deferred, so by DOMContentLoaded; the widgets render on `load`). A real
 *    MathJax 2 is left alone.
 */
(function () {
  "use strict";

  var script = document.currentScript;
  var vendor = new URL(".", script ? script.src : document.baseURI).href; // .../vendor/
  var dist = new URL("html-manager/dist/", vendor).href;

  // --- 1. asset URLs -----------------------------------------------------------------------
  window.__jupyter_widgets_assets_path__ = dist;
  if (window.requirejs && window.requirejs.config) {
    var paths = {};
    ["base", "base7", "controls", "controls7", "html-manager"].forEach(function (name) {
      paths["@jupyter-widgets/" + name] = dist + name;
    });
    // longest prefix wins: ".../html-manager/dist/libembed-amd" -> dist + "libembed-amd"
    paths["@jupyter-widgets/html-manager/dist"] = dist.replace(/\/$/, "");
    window.requirejs.config({ paths: paths });
  } else {
    console.warn("widgets-shim.js: require.js is not loaded; widgets will not render");
  }

  // --- 2. MathJax 2 API on MathJax 3 ---------------------------------------------------------
  function typeset(MJ, elements) {
    var run = function () {
      return MJ.typesetPromise ? MJ.typesetPromise(elements) : undefined;
    };
    if (MJ.startup && MJ.startup.promise) {
      MJ.startup.promise = MJ.startup.promise.then(run).catch(function (err) {
        console.warn("widgets-shim.js: MathJax typeset failed:", err);
      });
      return MJ.startup.promise;
    }
    return Promise.resolve().then(run);
  }

  function installHub() {
    var MJ = window.MathJax;
    // only on a loaded MathJax 3 (the object before that is just its configuration)
    if (!MJ || MJ.Hub || typeof MJ.version !== "string" || MJ.version.charAt(0) !== "3") {
      return;
    }
    var hub = {
      Queue: function () {
        var jobs = Array.prototype.slice.call(arguments);
        jobs.forEach(function (job) {
          if (typeof job === "function") {
            job();
          } else if (Array.isArray(job) && job[0] === "Typeset") {
            var el = job[2];
            typeset(MJ, el ? [el] : undefined);
          }
        });
      },
      Typeset: function (el) {
        return typeset(MJ, el ? [el] : undefined);
      },
      Config: function () {},
      Register: { StartupHook: function () {}, MessageHook: function () {} },
    };
    Object.defineProperty(MJ, "Hub", { value: hub, configurable: true, enumerable: false });
  }

  installHub();
  document.addEventListener("DOMContentLoaded", installHub);
  window.addEventListener("load", installHub); // registered before embed-amd's own handler
})();
