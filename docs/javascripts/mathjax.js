// MathJax 3 for pymdownx.arithmatex (generic mode), as mkdocs-material documents it:
// typeset only the spans and blocks arithmatex marks, again after each instant page change.
// (The tutorial page loads it twice, for the notebook and for the site: setting the same
// configuration again before MathJax loads is harmless.)
window.MathJax = {
  tex: {
    inlineMath: [["\\(", "\\)"]],
    displayMath: [["\\[", "\\]"]],
    processEscapes: true,
    processEnvironments: true,
  },
  options: {
    ignoreHtmlClass: ".*|",
    processHtmlClass: "arithmatex",
  },
};

if (typeof document$ !== "undefined") {
  document$.subscribe(() => {
    if (window.MathJax && MathJax.typesetPromise) {
      MathJax.startup.output.clearCache();
      MathJax.typesetClear();
      MathJax.texReset();
      MathJax.typesetPromise();
    }
  });
}
