#include "app/lookdev_page.h"

namespace illum {

namespace {

// JSON inside a <script> element: "</script>" or "<!--" in a string (an MTL comment, a file
// name) would end the script or change how it is read, and U+2028/U+2029 end a line in older
// JavaScript. These characters only occur inside JSON strings, where the escapes are the same
// string to JSON and JavaScript.
std::string scriptSafeJson(const std::string& json) {
  std::string out;
  out.reserve(json.size());
  for (size_t i = 0; i < json.size(); ++i) {
    const char c = json[i];
    if (c == '<')
      out += "\\u003c";
    else if (c == '>')
      out += "\\u003e";
    else if (c == '&')
      out += "\\u0026";
    else if (json.compare(i, 3, "\xE2\x80\xA8") == 0 || json.compare(i, 3, "\xE2\x80\xA9") == 0) {
      out += json[i + 2] == '\xA8' ? "\\u2028" : "\\u2029";
      i += 2;
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace

std::string lookdevPageHtml(const std::string& stateJson) {
  static const std::string page = R"HTML(<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>illum lookdev</title>
<style>
  body { background: #1b1b1b; color: #ddd; font: 14px sans-serif; margin: 0; display: flex; }
  #view { flex: 1; padding: 12px; text-align: center; }
  #view img { max-width: 100%; image-rendering: pixelated; }
  #side { width: 340px; padding: 12px; background: #252525; min-height: 100vh; }
  h1 { font-size: 16px; margin: 0 0 8px 0; }
  pre { white-space: pre-wrap; background: #1e1e1e; padding: 6px; }
  #error { color: #ff7b6b; }
  #error:empty { display: none; }
  td { padding: 1px 8px 1px 0; }
</style>
</head>
<body>
<div id="view"><img id="image" alt="lookdev render"></div>
<div id="side">
  <h1 id="material">illum lookdev</h1>
  <pre id="error"></pre>
  <table>
    <tr><td>pass</td><td id="pass">-</td></tr>
    <tr><td>spp</td><td id="spp">-</td></tr>
    <tr><td>time</td><td id="seconds">-</td></tr>
    <tr><td>first pass</td><td id="first">-</td></tr>
    <tr><td>updates</td><td id="version">0</td></tr>
    <tr><td>BVH builds</td><td id="bvh">-</td></tr>
  </table>
  <p><label>exposure <input id="exposure" type="range" min="-4" max="4" step="0.1" value="0">
    <span id="ev">0.0</span> EV</label></p>
  <pre id="parameters"></pre>
</div>
<script>
  const $ = (id) => document.getElementById(id);
  function exposure() {
    const ev = parseFloat($('exposure').value);
    $('ev').textContent = ev.toFixed(1);
    $('image').style.filter = 'brightness(' + Math.pow(2, ev) + ')';
  }
  $('exposure').addEventListener('input', exposure);
  function show(s) {
    $('material').textContent = s.material;
    $('error').textContent = s.error || '';
    $('pass').textContent = s.pass + ' of ' + s.passes;
    $('spp').textContent = s.spp + ' of ' + s.sppTotal;
    $('seconds').textContent = s.seconds.toFixed(2) + ' s';
    $('first').textContent = s.firstPassSeconds.toFixed(3) + ' s';
    $('version').textContent = s.version;
    $('bvh').textContent = s.bvhBuilds;
    $('parameters').textContent = s.parameters;
    if (s.image && s.version !== window.shownVersion) {
      window.shownVersion = s.version;
      $('image').src = '/image.png?v=' + s.version;
    }
    document.body.dataset.version = s.version;
  }
  show(__STATE__);  // the state when the page was served
  // ?hold=MS keeps the page loading for MS milliseconds (an image the server answers late), so
  // that a headless browser's --dump-dom sees the page after that time of live updates.
  const hold = new URLSearchParams(location.search).get('hold');
  if (hold) {
    const i = new Image();
    i.src = '/hold/' + parseInt(hold, 10);
    i.style.display = 'none';
    document.body.appendChild(i);
  }
  const events = new EventSource('/events');
  events.onmessage = (e) => show(JSON.parse(e.data));
  exposure();
</script>
</body>
</html>
)HTML";
  std::string out = page;
  out.replace(out.find("__STATE__"), 9, scriptSafeJson(stateJson));
  return out;
}

}  // namespace illum
