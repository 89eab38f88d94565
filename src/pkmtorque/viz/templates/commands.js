(function () {
  // the recorded scene: each command is a list of parts, base64 text or the index of a
  // shared blob (a mesh sent once, whatever the number of links that show it)
  var P = __DATA__;
  function bytes(s) {
    var b = atob(s), u = new Uint8Array(b.length);
    for (var i = 0; i < b.length; i++) u[i] = b.charCodeAt(i);
    return u;
  }
  var blobs = P.blobs.map(bytes);
  P.commands.forEach(function (parts) {
    var arrays = parts.map(function (p) { return typeof p === "number" ? blobs[p] : bytes(p); });
    var n = 0, at = 0;
    arrays.forEach(function (a) { n += a.length; });
    var u = new Uint8Array(n);
    arrays.forEach(function (a) { u.set(a, at); at += a.length; });
    viewer.handle_command_bytearray(u);
  });
})();
