(function () {
  // page.html#frame=K: pause the animation at frame K (0-based)
  var m = /(?:^#|&)frame=(\d+)/.exec(location.hash);
  if (!m) return;
  var k = parseInt(m[1], 10), fps = __FPS__, tries = 0;
  function go() {
    var a = viewer.animator;
    if (a && a.actions && a.actions.length) {
      a.pause();
      a.seek((k + 0.5) / fps);
      return;
    }
    if (tries++ < 1200) requestAnimationFrame(go);
  }
  requestAnimationFrame(go);
})();
