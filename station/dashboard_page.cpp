#include "station/dashboard_page.h"

namespace station {
namespace {

const char* kStyle = R"css(
body{margin:0;font:13px/1.35 system-ui,sans-serif;background:#f4f4f6;color:#222}
header{display:flex;gap:14px;align-items:center;padding:6px 10px;background:#223;color:#eee;flex-wrap:wrap}
header b{color:#fff} .pill{padding:1px 7px;border-radius:9px;background:#445}
.pill.HOLD,.pill.estop{background:#c22} .pill.AUTO{background:#285} .pill.manual{background:#a60}
main{display:grid;grid-template-columns:minmax(300px,1fr) 430px;gap:8px;padding:8px;height:calc(100vh - 48px);box-sizing:border-box}
#map{background:#ddd;min-height:300px;height:100%}
aside{overflow-y:auto}
section{background:#fff;border:1px solid #ccd;border-radius:4px;padding:6px;margin-bottom:8px}
h2{font-size:12px;margin:0 0 4px;color:#556;text-transform:uppercase;letter-spacing:.05em}
#controls{display:grid;grid-template-columns:1fr 1fr 1fr;gap:6px;align-items:start}
button{font:bold 13px system-ui;padding:8px;border-radius:4px;border:1px solid #889;background:#eef;cursor:pointer}
#estop{grid-column:1/4;background:#d11;color:#fff;font-size:20px;padding:14px;border-color:#900}
#joystick{grid-column:1/4;justify-self:center;touch-action:none;background:#eef;border-radius:50%;border:1px solid #99a}
#cmd-status{grid-column:1/4;color:#555;min-height:1.2em}
#gauges{display:grid;grid-template-columns:repeat(3,1fr);gap:5px}
.gauge{border:1px solid #dde;border-radius:3px;padding:3px 5px}
.gauge .v{font:bold 15px ui-monospace,monospace} .gauge .n{color:#667;font-size:11px}
.bar{height:4px;background:#eee;margin-top:2px} .bar i{display:block;height:4px;background:#37a}
.gauge.warn .bar i{background:#e90} .gauge.alarm{background:#fdd} .gauge.alarm .bar i{background:#c22}
.chart{height:120px;margin-bottom:6px}
#decisions{max-height:180px;overflow-y:auto;margin:0;padding-left:18px;font-size:12px}
#faults{color:#a00;font-weight:bold}
#token-box{grid-column:1/4}
)css";

const char* kScript = R"js(
(function () {
  'use strict';
  var G = window.georover = { updates: 0, maps: 0, last: null, map: null, errors: 0 };
  var token = (location.hash.match(/token=([0-9a-f]+)/) || [])[1] || sessionStorage.getItem('georover-token') || '';
  var tokenBox = document.getElementById('token');
  if (tokenBox) { tokenBox.value = token; tokenBox.onchange = function () { token = tokenBox.value.trim(); sessionStorage.setItem('georover-token', token); }; }
  function $(id) { return document.getElementById(id); }
  function text(id, v) { var e = $(id); if (e && e.textContent !== String(v)) e.textContent = v; }
  function fmt(v, d) { return (v === null || v === undefined || !isFinite(v)) ? '–' : Number(v).toFixed(d); }

  // The map: Leaflet in metres (CRS.Simple: lat = y, lng = x, REP 103 map frame).
  var map = L.map('map', { crs: L.CRS.Simple, minZoom: -4, maxZoom: 8, zoomSnap: 0.25, attributionControl: false });
  map.setView([0, 0], 4);
  L.control.scale({ imperial: false, metric: true }).addTo(map);
  var grid = null, fitted = false, hazards = L.layerGroup().addTo(map), zones = L.layerGroup().addTo(map);
  var trail = L.polyline([], { color: '#0055ff', weight: 2 }).addTo(map);
  var layerOverlays = {}, layerControl = L.control.layers(null, {}, { collapsed: true }).addTo(map);
  var stops = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
  function ramp(f) {
    f = Math.max(0, Math.min(1, f)) * (stops.length - 1);
    var i = Math.min(stops.length - 2, Math.floor(f)), u = f - i, a = stops[i], b = stops[i + 1];
    return [a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1]), a[2] + u * (b[2] - a[2])];
  }
  var robot = L.polygon([[0, 0], [0, 0], [0, 0]], { color: '#d40', weight: 2, fillOpacity: 0.7 }).addTo(map);
  var goal = null;  // the navigation's goal, drawn once there is one
  function gridImage(g) {
    var c = document.createElement('canvas'); c.width = g.w; c.height = g.h;
    var ctx = c.getContext('2d'), img = ctx.createImageData(g.w, g.h), cells = g.cells;
    for (var row = 0; row < g.h; ++row) for (var col = 0; col < g.w; ++col) {
      var s = cells.charCodeAt(row * g.w + col) - 48, j = ((g.h - 1 - row) * g.w + col) * 4;
      var v = s === 0 ? [250, 250, 250, 255] : s === 2 ? [20, 20, 20, 255] : [165, 165, 175, 255];
      img.data[j] = v[0]; img.data[j + 1] = v[1]; img.data[j + 2] = v[2]; img.data[j + 3] = v[3];
    }
    ctx.putImageData(img, 0, 0); return c.toDataURL();
  }
  function onMap(m) {
    G.maps++; G.map = m;
    if (m.grid) {
      var b = [[m.grid.oy, m.grid.ox], [m.grid.oy + m.grid.h * m.grid.r, m.grid.ox + m.grid.w * m.grid.r]];
      var url = gridImage(m.grid);
      if (grid) { grid.setUrl(url); grid.setBounds(L.latLngBounds(b)); } else { grid = L.imageOverlay(url, b).addTo(map); grid.bringToBack(); }
      if (!fitted) { map.fitBounds(b); fitted = true; }
    }
    if (m.track) trail.setLatLngs(m.track.map(function (p) { return [p[1], p[0]]; }));
    if (m.grid === null && grid) { map.removeLayer(grid); grid = null; }
    (m.layers || []).forEach(function (l) {
      var bin = atob(l.v), u = new Uint8Array(bin.length);
      for (var i = 0; i < bin.length; ++i) u[i] = bin.charCodeAt(i);
      var v = new Float32Array(u.buffer), lo = Infinity, hi = -Infinity;
      v.forEach(function (x) { if (isFinite(x)) { lo = Math.min(lo, x); hi = Math.max(hi, x); } });
      var g = { ox: l.grid.ox, oy: l.grid.oy, r: l.grid.r, w: l.grid.w, h: l.grid.h, cells: null };
      var span = hi > lo ? hi - lo : 1, c = document.createElement('canvas'); c.width = g.w; c.height = g.h;
      var ctx = c.getContext('2d'), img = ctx.createImageData(g.w, g.h);
      for (var row = 0; row < g.h; ++row) for (var col = 0; col < g.w; ++col) {
        var x = v[row * g.w + col], j = ((g.h - 1 - row) * g.w + col) * 4;
        if (!isFinite(x)) continue;
        var rgba = ramp((x - lo) / span); img.data[j] = rgba[0]; img.data[j + 1] = rgba[1]; img.data[j + 2] = rgba[2]; img.data[j + 3] = 170;
      }
      ctx.putImageData(img, 0, 0);
      var b = [[g.oy, g.ox], [g.oy + g.h * g.r, g.ox + g.w * g.r]], key = l.name + ' (' + l.unit + ')';
      if (!layerOverlays[key]) { layerOverlays[key] = L.imageOverlay(c.toDataURL(), b); layerControl.addOverlay(layerOverlays[key], key); }
      else layerOverlays[key].setUrl(c.toDataURL());
    });
    zones.clearLayers();
    (m.keep_out || []).forEach(function (z) { L.polygon(z.map(function (p) { return [p[1], p[0]]; }), { color: '#c00', weight: 2, fillOpacity: 0.25 }).addTo(zones); });
    hazards.clearLayers();
    (m.hazards || []).forEach(function (h) {
      L.circleMarker([h.y_m, h.x_m], { radius: 6, color: '#d00000', weight: 2 }).bindPopup(h.kind + ': ' + h.peak + ' ' + h.unit).addTo(hazards);
      if (h.uncertainty_m > 0) L.circle([h.y_m, h.x_m], { radius: h.uncertainty_m, color: '#d00000', weight: 1, fillOpacity: 0.08 }).addTo(hazards);
    });
  }

  // Charts: the last 10 minutes of a few series.
  var charts = {}, kKeep = 3000;
  function chart(id, labels) {
    charts[id] = { rows: [], labels: ['t (s)'].concat(labels), g: null, dirty: false };
  }
  chart('chart-gas', ['methane (ppm)', 'CO (ppm)', 'H2S (ppm)']);
  chart('chart-dose', ['dose rate (uSv/h)', 'temperature (C)']);
  chart('chart-battery', ['battery (V)', 'current (A)']);
  function push(id, row) {
    var c = charts[id]; c.rows.push(row); if (c.rows.length > kKeep) c.rows.shift(); c.dirty = true;
  }
  setInterval(function () {
    Object.keys(charts).forEach(function (id) {
      var c = charts[id]; if (!c.dirty || c.rows.length < 2) return; c.dirty = false;
      if (!c.g) c.g = new Dygraph($(id), c.rows, { labels: c.labels, legend: 'always', labelsSeparateLines: false, connectSeparatedPoints: true });
      else c.g.updateOptions({ file: c.rows });
    });
  }, 1000);

  function gauges(list) {
    var box = $('gauges');
    if (box.children.length !== list.length) {
      box.innerHTML = '';
      list.forEach(function () { var d = document.createElement('div'); d.className = 'gauge'; d.innerHTML = '<div class="n"></div><div class="v"></div><div class="bar"><i></i></div>'; box.appendChild(d); });
    }
    list.forEach(function (g, i) {
      var d = box.children[i], v = g.value;
      d.children[0].textContent = g.name + (g.unit ? ' (' + g.unit + ')' : '');
      d.children[1].textContent = fmt(v, g.digits === undefined ? 2 : g.digits);
      var f = (isFinite(v) && g.hi > g.lo) ? Math.max(0, Math.min(1, (v - g.lo) / (g.hi - g.lo))) : 0;
      d.children[2].firstChild.style.width = (100 * f).toFixed(1) + '%';
      d.className = 'gauge' + (g.level ? ' ' + g.level : '');
    });
  }

  function onState(s) {
    G.updates++; G.last = s;
    text('updates', G.updates);
    text('sim-time', fmt(s.t_s, 1) + ' s' + (s.real ? ' on the robot' : ' simulated'));
    text('state', s.state || '–');
    var rm = $('robot-mode'); rm.textContent = s.robot ? s.robot.mode : (s.replay ? 'replay' : 'no telemetry'); rm.className = 'pill ' + (s.robot ? s.robot.mode : '');
    if (s.replay) {
      $('replay-box').hidden = false; $('operator-box').hidden = true;
      var sl = $('replay-slider');
      sl.min = s.replay.t0_s; sl.max = s.replay.t1_s;
      if (!sliding) sl.value = s.t_s;
      text('replay-time', fmt(s.t_s, 1) + ' / ' + fmt(s.replay.t1_s, 1) + ' s at ' + s.replay.speed + 'x');
      text('play', s.replay.playing ? 'pause' : 'play');
    }
    var om = $('operator-mode'); om.textContent = s.operator ? s.operator.mode : '–'; om.className = 'pill ' + (s.operator ? s.operator.mode : '');
    text('link', s.link ? ('link ' + s.link.telemetry_frames + ' frames, ' + s.link.frame_errors + ' errors, age ' + fmt(s.link.age_s, 2) + ' s') : '');
    text('faults', s.robot && s.robot.faults.length ? 'faults: ' + s.robot.faults.join(', ') : '');
    text('explored', fmt(s.explored_m2, 1) + ' m2 explored');
    if (s.pose) {
      var x = s.pose.x_m, y = s.pose.y_m, c = Math.cos(s.pose.yaw_rad), sn = Math.sin(s.pose.yaw_rad);
      function pt(dx, dy) { return [y + sn * dx + c * dy, x + c * dx - sn * dy]; }
      robot.setLatLngs([pt(0.25, 0), pt(-0.18, 0.14), pt(-0.18, -0.14)]);
      var ll = trail.getLatLngs(), last = ll[ll.length - 1];
      if (!last || Math.hypot(last.lat - y, last.lng - x) > 0.05) trail.addLatLng([y, x]);
    }
    if (s.goal) {
      if (!goal) goal = L.circleMarker([s.goal.y_m, s.goal.x_m], { radius: 5, color: '#0a0', weight: 2 }).addTo(map);
      else goal.setLatLng([s.goal.y_m, s.goal.x_m]);
    }
    gauges(s.gauges || []);
    var r = s.readings || {};
    push('chart-gas', [s.t_s, r.methane_ppm, r.co_ppm, r.h2s_ppm]);
    push('chart-dose', [s.t_s, r.dose_usv_h, r.temperature_c]);
    push('chart-battery', [s.t_s, r.battery_v, r.battery_a]);
    var ol = $('decisions');
    if (s.decisions && ol.getAttribute('data-n') !== String(s.decisions_total)) {
      ol.setAttribute('data-n', String(s.decisions_total));
      ol.innerHTML = '';
      s.decisions.slice().reverse().forEach(function (d) {
        var li = document.createElement('li'); li.textContent = fmt(d.t_s, 1) + ' s  ' + d.from + ' → ' + d.to + ': ' + d.reason; ol.appendChild(li);
      });
    }
  }

  var es = new EventSource('/events');
  es.addEventListener('state', function (e) { try { onState(JSON.parse(e.data)); } catch (x) { G.errors++; } });
  es.addEventListener('map', function (e) { try { onMap(JSON.parse(e.data)); } catch (x) { G.errors++; } });
  es.onerror = function () { text('cmd-status', 'connection to the run lost; retrying'); };

  function post(cmd) {
    var h = { 'Content-Type': 'application/json' };
    if (token) h['X-Georover-Token'] = token;
    return fetch('/api/command', { method: 'POST', headers: h, body: JSON.stringify(cmd) })
      .then(function (r) { return r.json().then(function (j) { text('cmd-status', r.ok ? cmd.command + ' sent' : (r.status + ': ' + j.error)); return r.ok; }); })
      .catch(function () { text('cmd-status', cmd.command + ': not sent (no connection)'); return false; });
  }
  var sliding = false, slider = $('replay-slider');
  slider.addEventListener('input', function () { sliding = true; text('replay-time', fmt(Number(slider.value), 1) + ' s'); });
  slider.addEventListener('change', function () { sliding = false; post({ command: 'seek', t_s: Number(slider.value) }); });
  $('play').onclick = function () { post({ command: G.last && G.last.replay && G.last.replay.playing ? 'pause' : 'play' }); };
  $('estop').onclick = function () { post({ command: 'estop' }); };
  $('resume').onclick = function () { post({ command: 'resume' }); };
  $('manual').onclick = function () { post({ command: 'manual' }); };

  // The virtual joystick: up = forward, left = turn left (counter-clockwise); sent at 5 Hz while held.
  var js = $('joystick'), jctx = js.getContext('2d'), held = null, kMaxV = 0.3, kMaxW = 1.0;
  function drawStick(p) {
    var r = js.width / 2; jctx.clearRect(0, 0, js.width, js.height);
    jctx.beginPath(); jctx.arc(r, r, r - 2, 0, 2 * Math.PI); jctx.strokeStyle = '#99a'; jctx.stroke();
    jctx.beginPath(); jctx.arc(r + (p ? p[0] : 0) * (r - 20), r + (p ? p[1] : 0) * (r - 20), 18, 0, 2 * Math.PI);
    jctx.fillStyle = p ? '#a60' : '#bbc'; jctx.fill();
  }
  drawStick(null);
  function stick(e) {
    var b = js.getBoundingClientRect(), r = b.width / 2;
    var dx = (e.clientX - b.left - r) / (r - 20), dy = (e.clientY - b.top - r) / (r - 20), n = Math.hypot(dx, dy);
    if (n > 1) { dx /= n; dy /= n; }
    return [dx, dy];
  }
  js.addEventListener('pointerdown', function (e) { held = stick(e); js.setPointerCapture(e.pointerId); drawStick(held); });
  js.addEventListener('pointermove', function (e) { if (held) { held = stick(e); drawStick(held); } });
  function release() { if (held) { held = null; drawStick(null); post({ command: 'twist', speed_mps: 0, yaw_rate_radps: 0 }); } }
  js.addEventListener('pointerup', release); js.addEventListener('pointercancel', release);
  setInterval(function () {
    if (held && G.last && G.last.operator && G.last.operator.mode === 'manual')
      post({ command: 'twist', speed_mps: -held[1] * kMaxV, yaw_rate_radps: -held[0] * kMaxW });
  }, 200);
  document.body.setAttribute('data-ready', '1');
})();
)js";

}  // namespace

std::string dashboard_page(const std::string& title, const std::string& dygraphs_js, const std::string& dygraphs_css,
                           const std::string& leaflet_js, const std::string& leaflet_css, bool needs_token) {
  std::string esc;
  for (char c : title) esc += c == '<' ? std::string("&lt;") : c == '&' ? std::string("&amp;") : std::string(1, c);
  std::string h;
  h.reserve(dygraphs_js.size() + leaflet_js.size() + 32768);
  h += "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><meta name=\"viewport\" content=\"width=device-width\">\n";
  h += "<title>georover: " + esc + "</title>\n<style>" + leaflet_css + "</style>\n<style>" + dygraphs_css + "</style>\n<style>";
  h += kStyle;
  h += "</style></head>\n<body>\n<header><b>georover</b><span>" + esc +
       "</span><span id=\"sim-time\">–</span><span>state <span id=\"state\" class=\"pill\">–</span></span>"
       "<span>robot <span id=\"robot-mode\" class=\"pill\">–</span></span><span>operator <span id=\"operator-mode\" "
       "class=\"pill\">–</span></span><span id=\"explored\"></span><span id=\"link\"></span><span><span id=\"updates\">0</span> "
       "updates</span></header>\n<main><div id=\"map\"></div>\n<aside>\n"
       "<section id=\"replay-box\" hidden><h2>Replay</h2><button id=\"play\">pause</button> "
       "<input type=\"range\" id=\"replay-slider\" min=\"0\" max=\"1\" step=\"0.1\" value=\"0\" style=\"width:70%\"> "
       "<span id=\"replay-time\"></span></section>\n"
       "<section id=\"operator-box\"><h2>Operator</h2><div id=\"controls\"><button id=\"estop\">E-STOP</button>"
       "<button id=\"resume\">AUTONOMY</button><button id=\"manual\">MANUAL</button><span></span>"
       "<canvas id=\"joystick\" width=\"150\" height=\"150\" title=\"MANUAL: drag to drive\"></canvas>"
       "<div id=\"cmd-status\"></div>";
  if (needs_token) h += "<div id=\"token-box\">token <input id=\"token\" size=\"34\" autocomplete=\"off\"></div>";
  h += "</div></section>\n<section><h2>Robot and sensors</h2><div id=\"faults\"></div><div id=\"gauges\"></div></section>\n"
       "<section><h2>Gas</h2><div id=\"chart-gas\" class=\"chart\"></div><h2>Dose rate, temperature</h2>"
       "<div id=\"chart-dose\" class=\"chart\"></div><h2>Battery</h2><div id=\"chart-battery\" class=\"chart\"></div></section>\n"
       "<section><h2>Decisions</h2><ol id=\"decisions\"></ol></section>\n</aside></main>\n";
  h += "<script>" + leaflet_js + "</script>\n<script>" + dygraphs_js + "</script>\n<script>";
  h += kScript;
  h += "</script>\n</body></html>\n";
  return h;
}

}  // namespace station
