(function () {
  var D = __DATA__;
  var box = document.getElementById("pkm-overlay");
  function el(tag, style, text) {
    var e = document.createElement(tag);
    if (style) e.style.cssText = style;
    if (text !== undefined) e.textContent = text;
    return e;
  }
  box.appendChild(el("div", "font-weight:bold;margin-bottom:3px", D.title));
  var bars = [], vals = [];
  for (var i = 0; i < D.names.length; i++) {
    var row = el("div", "display:flex;align-items:center;gap:6px;margin:2px 0");
    row.appendChild(el("span", "min-width:28px;overflow:hidden;text-overflow:ellipsis;" +
                       "white-space:nowrap;max-width:60px", D.names[i]));
    var track = el("span", "flex:1;height:10px;background:#e3e3e3;border-radius:2px;" +
                   "position:relative");
    var bar = el("span", "position:absolute;left:0;top:0;bottom:0;border-radius:2px");
    track.appendChild(bar);
    row.appendChild(track);
    var val = el("span", "min-width:84px;text-align:right;font-family:monospace;" +
                 "font-size:11px");
    row.appendChild(val);
    box.appendChild(row);
    bars.push(bar);
    vals.push(val);
  }
  var peak = el("div", "margin-top:3px");
  box.appendChild(peak);
  var legend = el("div", "display:flex;align-items:center;gap:4px;margin-top:4px;" +
                  "font-size:11px;color:#444");
  legend.appendChild(el("span", "", "0"));
  legend.appendChild(el("span", "flex:1;height:8px;background:linear-gradient(to right," +
                        D.blue + "," + D.red + ")"));
  legend.appendChild(el("span", "", "1 = max |tau|"));
  box.appendChild(legend);
  var extra = el("div", "margin-top:3px;color:#444");
  box.appendChild(extra);
  var last = -1;
  function show(k) {
    for (var i = 0; i < D.names.length; i++) {
      var t = D.taus[k][i];
      bars[i].style.width = (D.scale > 0 ? 100 * Math.abs(t) / D.scale : 0) + "%";
      bars[i].style.background = D.colors[k][i];
      vals[i].textContent = (t >= 0 ? "+" : "") + t.toPrecision(3) + " " + D.units[i];
    }
    peak.textContent = "max |tau| = " + D.peaks[k].toPrecision(4) +
      (D.taus.length > 1 ? "   frame " + (k + 1) + "/" + D.taus.length : "");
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
