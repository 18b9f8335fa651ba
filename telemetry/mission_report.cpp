#include "telemetry/mission_report.h"

#include "telemetry/base64.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "telemetry/web_assets.h"

namespace telemetry {

namespace {

std::string html_escape(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

// A number for the JSON block: 6 significant digits, null for NaN and infinities.
void num(std::string& out, double v, int digits = 6) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  out += buf;
}

void num_array(std::string& out, const std::vector<double>& v, int digits = 6) {
  out += '[';
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) out += ',';
    num(out, v[i], digits);
  }
  out += ']';
}

// Little-endian float32 values as base64 (NaN and infinities stay NaN/inf): a tenth of the JSON text's parse
// time for the long series, and 4 bytes a value.
void f32_base64(std::string& out, const std::vector<double>& v) {
  out += '"';
  out += telemetry::f32_base64(std::vector<float>(v.begin(), v.end()));
  out += '"';
}

void grid_json(std::string& out, const ReportGrid& g) {
  out += "{\"ox\":";
  num(out, g.origin_x_m, 9);
  out += ",\"oy\":";
  num(out, g.origin_y_m, 9);
  out += ",\"r\":";
  num(out, g.resolution_m, 9);
  out += ",\"w\":" + std::to_string(g.width) + ",\"h\":" + std::to_string(g.height) + "}";
}

std::string json_string(const std::string& s) { return nlohmann::json(s).dump(); }

std::string fmt(double v, int digits = 4) {
  if (std::isnan(v)) return "–";
  if (std::isinf(v)) return v > 0 ? "∞" : "−∞";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

// The data block; "</" is written as "<\/" so no string can close the script element.
std::string data_json(const MissionReport& r) {
  std::string o = "{\"map\":{\"grid\":";
  grid_json(o, r.map.grid);
  o += ",\"cells\":\"";
  for (uint8_t c : r.map.cells) o += char('0' + (c > 2 ? 1 : c));
  o += "\"},\"layers\":[";
  for (std::size_t i = 0; i < r.layers.size(); ++i) {
    const ReportLayer& l = r.layers[i];
    if (i) o += ',';
    o += "{\"name\":" + json_string(l.name) + ",\"unit\":" + json_string(l.unit) + ",\"grid\":";
    grid_json(o, l.grid);
    o += ",\"v\":";
    f32_base64(o, std::vector<double>(l.values.begin(), l.values.end()));
    o += '}';
  }
  o += "],\"tracks\":[";
  for (std::size_t i = 0; i < r.tracks.size(); ++i) {
    const ReportTrack& t = r.tracks[i];
    if (i) o += ',';
    o += "{\"name\":" + json_string(t.name) + ",\"color\":" + json_string(t.color) + ",\"x\":";
    num_array(o, t.x_m, 7);
    o += ",\"y\":";
    num_array(o, t.y_m, 7);
    o += '}';
  }
  const auto polygons = [&](const std::vector<ReportPolygon>& ps) {
    o += '[';
    for (std::size_t i = 0; i < ps.size(); ++i) {
      if (i) o += ',';
      o += "{\"x\":";
      num_array(o, ps[i].x_m, 7);
      o += ",\"y\":";
      num_array(o, ps[i].y_m, 7);
      o += '}';
    }
    o += ']';
  };
  o += "],\"keep_out\":";
  polygons(r.keep_out);
  o += ",\"obstacles\":";
  polygons(r.obstacles_truth);
  o += ",\"hazards\":[";
  for (std::size_t i = 0; i < r.hazards.size(); ++i) {
    const ReportHazard& h = r.hazards[i];
    if (i) o += ',';
    o += "{\"kind\":" + json_string(h.kind) + ",\"x\":";
    num(o, h.x_m, 7);
    o += ",\"y\":";
    num(o, h.y_m, 7);
    o += ",\"peak\":";
    num(o, h.peak);
    o += ",\"unit\":" + json_string(h.unit) + ",\"u\":";
    num(o, h.uncertainty_m);
    o += '}';
  }
  o += "],\"samples\":[";
  for (std::size_t i = 0; i < r.samples.size(); ++i) {
    const ReportSample& s = r.samples[i];
    if (i) o += ',';
    o += "{\"kind\":" + json_string(s.kind) + ",\"x\":";
    num(o, s.x_m, 7);
    o += ",\"y\":";
    num(o, s.y_m, 7);
    o += '}';
  }
  o += "],\"charts\":[";
  std::map<std::string, std::vector<const ReportSeries*>> charts;
  std::vector<std::string> order;
  for (const ReportSeries& s : r.series) {
    if (!charts.count(s.chart)) order.push_back(s.chart);
    charts[s.chart].push_back(&s);
  }
  for (std::size_t c = 0; c < order.size(); ++c) {
    if (c) o += ',';
    o += "{\"name\":" + json_string(order[c]) + ",\"series\":[";
    const auto& ss = charts[order[c]];
    for (std::size_t k = 0; k < ss.size(); ++k) {
      if (k) o += ',';
      o += "{\"name\":" + json_string(ss[k]->name) + ",\"t\":";
      f32_base64(o, ss[k]->t_s);
      o += ",\"v\":";
      f32_base64(o, ss[k]->values);
      o += '}';
    }
    o += "]}";
  }
  o += "]}";
  std::string safe;
  safe.reserve(o.size());
  for (std::size_t i = 0; i < o.size(); ++i) {
    if (o[i] == '<' && i + 1 < o.size() && o[i + 1] == '/') {
      safe += "<\\/";
      ++i;
    } else {
      safe += o[i];
    }
  }
  return safe;
}

const char* kPageScript = R"js(
(function () {
  var t0 = performance.now(), marks = ['script starts ' + Math.round(t0) + ' ms after navigation'];
  function mark(what) { marks.push(what + ' ' + Math.round(performance.now() - t0) + ' ms'); }
  function done(state) {
    document.body.setAttribute('data-timing', marks.join(', '));
    document.body.setAttribute('data-rendered', state);
  }
  try {
    var D = JSON.parse(document.getElementById('report-data').textContent);
    function f32(b64) {
      var bin = atob(b64), n = bin.length, u = new Uint8Array(n);
      for (var i = 0; i < n; ++i) u[i] = bin.charCodeAt(i);
      return new Float32Array(u.buffer);
    }
    D.layers.forEach(function (l) { l.v = f32(l.v); });
    D.charts.forEach(function (c) { c.series.forEach(function (s) { s.t = f32(s.t); s.v = f32(s.v); }); });
    mark('parsed');
    var map = L.map('map', { crs: L.CRS.Simple, minZoom: -6, maxZoom: 8, zoomSnap: 0.25, attributionControl: false });
    function bounds(g) { return [[g.oy, g.ox], [g.oy + g.h * g.r, g.ox + g.w * g.r]]; }
    function image(g, colour) {
      var c = document.createElement('canvas'); c.width = g.w; c.height = g.h;
      var ctx = c.getContext('2d'), img = ctx.createImageData(g.w, g.h);
      for (var row = 0; row < g.h; ++row) for (var col = 0; col < g.w; ++col) {
        var rgba = colour(row * g.w + col), j = ((g.h - 1 - row) * g.w + col) * 4;
        img.data[j] = rgba[0]; img.data[j + 1] = rgba[1]; img.data[j + 2] = rgba[2]; img.data[j + 3] = rgba[3];
      }
      ctx.putImageData(img, 0, 0); return c.toDataURL();
    }
    var overlays = {};
    // The view first: Leaflet's vector layers cannot be drawn on a map without one.
    var view = null;
    function extend(b) { view = view ? view.extend(b) : L.latLngBounds(b); }
    if (D.map.grid.w > 0) extend(bounds(D.map.grid));
    D.tracks.forEach(function (t) { t.x.forEach(function (x, i) { if (x !== null && t.y[i] !== null) extend([[t.y[i], x], [t.y[i], x]]); }); });
    if (view) map.fitBounds(view.pad(0.05)); else map.setView([0, 0], 0);
    if (D.map.grid.w > 0) {
      var cells = D.map.cells;
      var occ = L.imageOverlay(image(D.map.grid, function (i) {
        var c = cells.charCodeAt(i) - 48;
        return c === 0 ? [250, 250, 250, 255] : c === 2 ? [20, 20, 20, 255] : [160, 160, 170, 255];
      }), bounds(D.map.grid)).addTo(map);
      overlays['occupancy map'] = occ;
    }
    var stops = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
    function ramp(f) {
      f = Math.max(0, Math.min(1, f)) * (stops.length - 1);
      var i = Math.min(stops.length - 2, Math.floor(f)), u = f - i, a = stops[i], b = stops[i + 1];
      return [a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1]), a[2] + u * (b[2] - a[2]), 190];
    }
    D.layers.forEach(function (l) {
      var lo = Infinity, hi = -Infinity;
      l.v.forEach(function (v) { if (isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); } });
      if (!(hi >= lo)) return;
      var span = hi > lo ? hi - lo : 1;
      var ov = L.imageOverlay(image(l.grid, function (i) {
        var v = l.v[i]; return !isFinite(v) ? [0, 0, 0, 0] : ramp((v - lo) / span);
      }), bounds(l.grid));
      overlays[l.name + ' (' + l.unit + ') ' + lo.toPrecision(3) + '–' + hi.toPrecision(3)] = ov;
    });
    function poly(p) { return p.x.map(function (x, i) { return [p.y[i], x]; }); }
    if (D.obstacles.length) {
      var obs = L.layerGroup(D.obstacles.map(function (p) {
        return L.polygon(poly(p), { color: '#884400', weight: 1, fillOpacity: 0.15 });
      })).addTo(map);
      overlays['obstacles (truth)'] = obs;
    }
    if (D.keep_out.length) {
      overlays['keep-out zones'] = L.layerGroup(D.keep_out.map(function (p) {
        return L.polygon(poly(p), { color: '#cc0000', weight: 2, fillOpacity: 0.25 });
      })).addTo(map);
    }
    D.tracks.forEach(function (t) {
      var pl = L.polyline(poly(t), { color: t.color || '#0055ff', weight: 2 }).addTo(map);
      overlays['track: ' + t.name] = pl;
    });
    var hz = L.layerGroup(D.hazards.map(function (h) {
      var g = L.layerGroup();
      L.circleMarker([h.y, h.x], { radius: 6, color: '#d00000', weight: 2 })
        .bindPopup(h.kind + ': ' + h.peak + ' ' + h.unit + (h.u === null ? ' (not located)' : ', 1σ ' + h.u.toFixed(2) + ' m'))
        .addTo(g);
      if (h.u !== null && h.u > 0) L.circle([h.y, h.x], { radius: h.u, color: '#d00000', weight: 1, fillOpacity: 0.1 }).addTo(g);
      return g;
    })).addTo(map);
    overlays['hazards'] = hz;
    overlays['samples'] = L.layerGroup(D.samples.map(function (s) {
      return L.circleMarker([s.y, s.x], { radius: 5, color: '#0077aa', fillOpacity: 0.8 }).bindPopup(s.kind);
    })).addTo(map);
    L.control.layers(null, overlays, { collapsed: false }).addTo(map);
    mark('map');
    L.control.scale({ imperial: false, metric: true }).addTo(map);
    var kBuckets = 1500;
    // A chart's data as columns: one time array and one value array per series (NaN = no value).
    function columns(c) {
      var n = c.series.length, a0 = c.series[0].t;
      var same = c.series.every(function (s) { return s.t.length === a0.length && s.t[0] === a0[0] && s.t[s.t.length - 1] === a0[a0.length - 1]; });
      if (same) return { t: a0, v: c.series.map(function (s) { return s.v; }) };
      var total = 0; c.series.forEach(function (s) { total += s.t.length; });
      var t = new Float64Array(total), v = c.series.map(function () { return new Float32Array(total); });
      var at = c.series.map(function () { return 0; }), m = 0;
      for (;;) {
        var tmin = Infinity;
        for (var k = 0; k < n; ++k) if (at[k] < c.series[k].t.length) tmin = Math.min(tmin, c.series[k].t[at[k]]);
        if (tmin === Infinity) break;
        t[m] = tmin;
        for (var k = 0; k < n; ++k) {
          var s = c.series[k];
          v[k][m] = at[k] < s.t.length && s.t[at[k]] === tmin ? s.v[at[k]++] : NaN;
        }
        ++m;
      }
      return { t: t.subarray(0, m), v: v.map(function (x) { return x.subarray(0, m); }) };
    }
    function lowerBound(t, x) {
      var a = 0, b = t.length;
      while (a < b) { var m = (a + b) >> 1; if (t[m] < x) a = m + 1; else b = m; }
      return a;
    }
    // Rows for the time range [lo, hi]: every point when there are few, else the minimum and maximum of every
    // series in each of kBuckets buckets.
    function decimate(col, lo, hi) {
      var t = col.t, n = col.v.length, out = [];
      var a = lo === -Infinity ? 0 : Math.max(0, lowerBound(t, lo) - 1);
      var b = hi === Infinity ? t.length : Math.min(t.length, lowerBound(t, hi) + 1);
      function val(k, i) { var x = col.v[k][i]; return isFinite(x) ? x : null; }
      if (b - a <= 2 * kBuckets) {
        for (var i = a; i < b; ++i) { var r = [t[i]]; for (var k = 0; k < n; ++k) r.push(val(k, i)); out.push(r); }
        return out;
      }
      var per = (b - a) / kBuckets;
      for (var q = 0; q < kBuckets; ++q) {
        var i0 = a + Math.floor(q * per), i1 = Math.max(i0 + 1, a + Math.floor((q + 1) * per));
        var mn = [t[i0]], mx = [t[i1 - 1]];
        for (var k = 0; k < n; ++k) {
          var lo_ = Infinity, hi_ = -Infinity, vk = col.v[k];
          for (var i = i0; i < i1; ++i) { var x = vk[i]; if (x < lo_) lo_ = x; if (x > hi_) hi_ = x; }
          mn.push(lo_ === Infinity ? null : lo_); mx.push(hi_ === -Infinity ? null : hi_);
        }
        out.push(mn);
        if (mx[0] > mn[0]) out.push(mx);
      }
      return out;
    }
    var charts = document.getElementById('charts'), drawn = 0;
    D.charts.forEach(function (c) {
      var div = document.createElement('div'); div.className = 'chart'; charts.appendChild(div);
      var col = columns(c);
      // Drawn from at most kBuckets min/max pairs per series of the visible time range: the whole range at
      // first, the zoomed range after each zoom (every point is shown once zoomed in far enough).
      var g = new Dygraph(div, decimate(col, -Infinity, Infinity), {
        title: c.name, labels: ['t (s)'].concat(c.series.map(function (s) { return s.name; })),
        xlabel: 'time (s)', connectSeparatedPoints: true, legend: 'always', labelsSeparateLines: false,
        animatedZooms: false,
        zoomCallback: function (lo, hi) { g.updateOptions({ file: decimate(col, lo, hi) }); }
      });
      ++drawn;
      mark('chart ' + drawn);
    });
    done(drawn === D.charts.length ? 'ok' : 'error: ' + drawn + ' of ' + D.charts.length + ' charts');
  } catch (e) {
    done('error: ' + e + ' ' + (e.stack || '').split('\n').slice(0, 3).join(' / '));
  }
})();
)js";

}  // namespace

std::string render_mission_report(const MissionReport& r) {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>" << html_escape(r.title) << "</title>\n";
  h << "<style>" << web_assets::join(web_assets::kLeafletCss) << "</style>\n";
  h << "<style>" << web_assets::join(web_assets::kDygraphCss) << "</style>\n";
  h << "<style>body{font-family:sans-serif;margin:1em 2em;color:#222}#map{height:620px;border:1px solid #999}"
       "table{border-collapse:collapse;margin:0.5em 0 1.5em}td,th{border:1px solid #bbb;padding:2px 8px;font-size:90%}"
       "th{background:#eee}.chart{width:100%;height:300px;margin-bottom:3em}"
       ".leaflet-image-layer{image-rendering:pixelated}</style>\n";
  h << "</head><body data-rendered=\"pending\">\n<h1>" << html_escape(r.title) << "</h1>\n";
  h << "<h2>Summary</h2>\n<table>";
  for (const auto& kv : r.summary) h << "<tr><th>" << html_escape(kv.first) << "</th><td>" << html_escape(kv.second) << "</td></tr>";
  h << "</table>\n<h2>Map</h2>\n<div id=\"map\"></div>\n";
  h << "<p>x east, y north (m). Layers and tracks can be switched in the box at the top right; scroll to zoom.</p>\n";
  h << "<h2>Hazards</h2>\n<table><tr><th>kind</th><th>x (m)</th><th>y (m)</th><th>peak</th><th>unit</th>"
       "<th>1σ radius (m)</th><th>error to truth (m)</th><th>note</th></tr>";
  for (const ReportHazard& z : r.hazards)
    h << "<tr><td>" << html_escape(z.kind) << "</td><td>" << fmt(z.x_m) << "</td><td>" << fmt(z.y_m) << "</td><td>"
      << fmt(z.peak) << "</td><td>" << html_escape(z.unit) << "</td><td>"
      << (std::isinf(z.uncertainty_m) ? std::string("not located") : fmt(z.uncertainty_m, 3)) << "</td><td>"
      << fmt(z.true_error_m, 3) << "</td><td>" << html_escape(z.note) << "</td></tr>";
  h << "</table>\n<h2>Samples</h2>\n<table><tr><th>kind</th><th>t (s)</th><th>x (m)</th><th>y (m)</th><th>values</th></tr>";
  for (const ReportSample& s : r.samples) {
    h << "<tr><td>" << html_escape(s.kind) << "</td><td>" << fmt(s.t_s, 6) << "</td><td>" << fmt(s.x_m) << "</td><td>"
      << fmt(s.y_m) << "</td><td>";
    for (std::size_t i = 0; i < s.values.size(); ++i)
      h << (i ? ", " : "") << html_escape(s.values[i].first) << " " << fmt(s.values[i].second);
    h << "</td></tr>";
  }
  h << "</table>\n<h2>Decisions</h2>\n<table><tr><th>t (s)</th><th>from</th><th>to</th><th>reason</th></tr>";
  for (const ReportDecision& d : r.decisions)
    h << "<tr><td>" << fmt(d.t_s, 6) << "</td><td>" << html_escape(d.from) << "</td><td>" << html_escape(d.to)
      << "</td><td>" << html_escape(d.reason) << "</td></tr>";
  h << "</table>\n<h2>Sensors</h2>\n<p>Drag to zoom, shift-drag to pan, double-click to reset. Each chart draws the "
       "minimum and maximum of every series in 1,500 time buckets of the visible range, so zooming in shows every "
       "point.</p>\n<div id=\"charts\"></div>\n";
  h << "<script type=\"application/json\" id=\"report-data\">" << data_json(r) << "</script>\n";
  h << "<script>" << web_assets::join(web_assets::kLeafletJs) << "</script>\n";
  h << "<script>" << web_assets::join(web_assets::kDygraphJs) << "</script>\n";
  h << "<script>" << kPageScript << "</script>\n</body></html>\n";
  return h.str();
}

void write_mission_report(const MissionReport& report, const std::string& path) {
  std::ofstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error("cannot write " + path);
  f << render_mission_report(report);
  if (!f) throw std::runtime_error("cannot write " + path);
}

}  // namespace telemetry
