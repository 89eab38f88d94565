(function () {
  var D = __DATA__;
  var box = document.getElementById("pkm-overlay");
  function el(tag, cls, text) {
    var e = document.createElement(tag);
    if (cls) e.className = cls;
    if (text !== undefined) e.textContent = text;
    return e;
  }
  // a name whole, with break opportunities after its underscores (no text added)
  function name(text) {
    var e = el("span", "pkm-name"), parts = text.split("_");
    for (var i = 0; i < parts.length; i++) {
      e.appendChild(document.createTextNode(parts[i] + (i < parts.length - 1 ? "_" : "")));
      if (i < parts.length - 1) e.appendChild(document.createElement("wbr"));
    }
    e.title = text;
    return e;
  }
  box.appendChild(el("div", "pkm-title", D.title));
  var rows = el("div", "pkm-rows");
  var bars = [], vals = [];
  for (var i = 0; i < D.names.length; i++) {
    rows.appendChild(name(D.names[i]));
    var track = el("span", "pkm-track"), bar = el("span", "pkm-bar");
    track.appendChild(bar);
    rows.appendChild(track);
    var val = el("span", "pkm-value");
    rows.appendChild(val);
    bars.push(bar);
    vals.push(val);
  }
  box.appendChild(rows);
  var peak = el("div", "pkm-line pkm-peak");
  peak.id = "pkm-peak";
  box.appendChild(peak);
  var frame = null;
  if (D.taus.length > 1) {
    frame = el("div", "pkm-line pkm-frame");
    frame.id = "pkm-frame";
    box.appendChild(frame);
  }
  var legend = el("div", "pkm-legend");
  legend.appendChild(el("span", "", "0"));
  var gradient = el("span", "pkm-gradient");
  gradient.style.background = "linear-gradient(to right," + D.blue + "," + D.red + ")";
  legend.appendChild(gradient);
  legend.appendChild(el("span", "", "max |tau|"));
  box.appendChild(legend);
  var extra = el("div", "pkm-note pkm-wrench");
  extra.id = "pkm-wrench";
  box.appendChild(extra);
  var last = -1;
  function show(k) {
    for (var i = 0; i < D.names.length; i++) {
      var t = D.taus[k][i];
      bars[i].style.width = (D.scale > 0 ? 100 * Math.abs(t) / D.scale : 0) + "%";
      bars[i].style.background = D.colors[k][i];
      vals[i].textContent = (t >= 0 ? "+" : "") + t.toPrecision(3) + " " + D.units[i];
    }
    peak.textContent = "max |tau| = " + D.peaks[k].toPrecision(4) + (D.unit ? " " + D.unit : "");
    if (frame) frame.textContent = "frame " + (k + 1) + " / " + D.taus.length;
    extra.textContent = D.wrench[Math.min(k, D.wrench.length - 1)] || "";
    last = k;
  }
  show(0);
  if (D.taus.length > 1) {
    var tick = function () {
      var t = 0;
      try {
        var acts = viewer.animator.actions || [];
        for (var j = 0; j < acts.length; j++) t = Math.max(t, acts[j].time);
      } catch (e) { t = 0; }
      var k = Math.min(D.taus.length - 1, Math.max(0, Math.floor(t * D.fps + 1e-6)));
      if (k !== last) show(k);
      requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
  }
})();
