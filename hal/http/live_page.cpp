#include "hal/http/live_page.hpp"

namespace arkin::hal {

const std::string_view kLivePage = R"arkinpage(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><meta name="viewport" content="width=device-width, initial-scale=1">
<title>arkin live</title>
<style>
body{margin:0;font:13px/1.35 system-ui,sans-serif;background:#14171c;color:#dde3ea}
header{display:flex;gap:16px;align-items:baseline;padding:8px 14px;background:#1d2229;border-bottom:1px solid #2c333d}
header h1{font-size:16px;margin:0}.badge{padding:1px 8px;border-radius:9px;background:#2f6f3e}
.badge.ended{background:#555}.badge.paused{background:#8a6d1a}.badge.lost{background:#8a2a2a}
main{display:grid;grid-template-columns:minmax(320px,1fr) 520px;gap:12px;padding:12px}
#video{width:100%;background:#000;border:1px solid #2c333d}
section{background:#1d2229;border:1px solid #2c333d;border-radius:4px;padding:8px 10px;margin-bottom:10px}
h2{font-size:12px;letter-spacing:.03em;color:#8fa1b3;margin:0 0 6px}
table{border-collapse:collapse;width:100%}td,th{padding:1px 4px;text-align:right;font-variant-numeric:tabular-nums}
td:first-child,th:first-child{text-align:left}th{color:#8fa1b3;font-weight:normal}
.spark{width:120px;height:22px;vertical-align:middle}.bad{color:#ff7b72}.ok{color:#7ee787}
.kv{display:grid;grid-template-columns:auto 1fr;gap:1px 10px}.kv span:nth-child(odd){color:#8fa1b3}
button{background:#2c333d;color:#dde3ea;border:1px solid #46505c;border-radius:3px;padding:3px 10px}
button.on{background:#2f6f3e;border-color:#3f8f52}button:disabled{opacity:.4}
</style></head><body>
<header><h1>arkin live</h1><span id="scene">…</span><span id="mode"></span><span id="badge" class="badge">connecting</span>
<span id="controls" hidden><button id="pause">pause</button> <button id="resume">resume</button> <button id="repick" title="the pen's frame pick starts again">re-pick frame</button>
<span id="modectl">mode <button id="m-interactive" data-mode="interactive" title="IK on marker 1">interactive</button> <button id="m-replay" data-mode="replay" title="the scene's trajectory from t = 0">replay</button> <span id="modemsg"></span></span></span></header>
<main><div><img id="video" alt="live frames (MJPEG)">
<section><h2>Frame</h2><div class="kv" id="frame"></div></section></div>
<div>
<section><h2>Stages in µs: the last frames, percentiles of the run</h2><table id="stages"><thead><tr><th>stage</th><th>now</th>
<th>trend</th><th>p50</th><th>p99</th><th>p99.9</th><th>max</th><th>over</th></tr></thead><tbody></tbody></table></section>
<section><h2>Run</h2><div class="kv" id="run"></div></section>
<section><h2>Joints (rad | m)</h2><table id="joints"><thead><tr><th>joint</th><th>target</th><th>shown</th></tr></thead>
<tbody></tbody></table></section>
<section><h2>Detection and IK</h2><div class="kv" id="detect"></div></section>
<section><h2>CAN</h2><table id="nodes"><thead><tr><th>node</th><th>state</th><th>heartbeat</th></tr></thead><tbody></tbody></table>
<div class="kv" id="can"></div></section>
</div></main>
<script>
"use strict";
const token = new URLSearchParams(location.search).get("token") || "";
const q = token ? "?token=" + encodeURIComponent(token) : "";
const $ = id => document.getElementById(id);
const history = {};  // stage -> last values (µs)
const kHistory = 240;
let lastFrame = null, lastEventMs = 0, lastStatus = null, statusError = false;
function esc(v) { return String(v).replace(/[&<>"]/g, c => ({"&":"&amp;","<":"&lt;",">":"&gt;","\"":"&quot;"}[c])); }
function kv(el, pairs) { el.innerHTML = pairs.map(([k, v]) => "<span>" + esc(k) + "</span><span>" + v + "</span>").join(""); }
function fmt(v, d) { return typeof v === "number" ? v.toFixed(d === undefined ? (Math.abs(v) >= 100 ? 0 : 1) : d) : esc(v); }
function spark(canvas, values, budget) {
  const w = canvas.width = canvas.clientWidth * devicePixelRatio, h = canvas.height = canvas.clientHeight * devicePixelRatio;
  const g = canvas.getContext("2d"); g.clearRect(0, 0, w, h);
  if (values.length < 2) return;
  const top = Math.max(budget || 0, ...values) * 1.1 || 1;
  if (budget > 0) { g.strokeStyle = "#8a2a2a"; g.beginPath(); g.moveTo(0, h - budget / top * h); g.lineTo(w, h - budget / top * h); g.stroke(); }
  g.strokeStyle = "#58a6ff"; g.lineWidth = devicePixelRatio; g.beginPath();
  values.forEach((v, i) => { const x = i / (kHistory - 1) * w, y = h - v / top * h; i ? g.lineTo(x, y) : g.moveTo(x, y); });
  g.stroke();
}
let summary = {};
function stageRows() {
  const body = $("stages").tBodies[0], names = Object.keys(history);
  for (const n of Object.keys(summary.stages || {})) if (!names.includes(n)) names.push(n);
  for (const n of names) {
    let row = body.querySelector("tr[data-stage='" + n + "']");
    if (!row) {
      row = body.insertRow(); row.dataset.stage = n;
      row.innerHTML = "<td>" + esc(n) + "</td><td></td><td><canvas class='spark'></canvas></td><td></td><td></td><td></td><td></td><td></td>";
    }
    const h = history[n] || [], s = (summary.stages || {})[n] || {};
    row.cells[1].textContent = h.length ? fmt(h[h.length - 1]) : "";
    spark(row.cells[2].firstChild, h, s.budget_us);
    ["p50_us", "p99_us", "p999_us", "max_us"].forEach((k, i) => row.cells[3 + i].textContent = s[k] === undefined ? "" : fmt(s[k]));
    row.cells[7].textContent = s.overruns === undefined ? "" : s.overruns;
    row.cells[7].className = s.overruns > 0 ? "bad" : "";
  }
}
function modeText(f) { return f && f.mode ? f.mode + (f.switching ? " (switching)" : "") : ""; }
function showFrame(f) {
  kv($("frame"), [["frame", f.frame], ["mode", esc(modeText(f))], ["markers", f.markers], ["base", esc(f.base)], ["sensor", esc(f.sensor)],
    ["IK", "<span class='" + (f.ik === "ok" || f.ik === "none" ? "ok" : "bad") + "'>" + esc(f.ik) + "</span>"],
    ["position error", fmt(f.ik_position_error_m * 1000, 2) + " mm"], ["targets valid", f.targets_valid],
    ["deadline missed", "<span class='" + (f.deadline_missed ? "bad" : "ok") + "'>" + f.deadline_missed + "</span>"]]);
  for (const b of document.querySelectorAll("#modectl button")) b.classList.toggle("on", b.dataset.mode === f.mode);
  const jb = $("joints").tBodies[0]; jb.innerHTML = "";
  (f.q_target || []).forEach((v, i) => { const r = jb.insertRow(); r.innerHTML = "<td>" + (i + 1) + "</td><td>" + fmt(v, 4) + "</td><td>" + fmt((f.q_shown || [])[i], 4) + "</td>"; });
}
// The header's mode line: the frames' own mode, then the run's (no summary yet: only what the frames say).
function modeLine() {
  const c = (summary && summary.config) || {};
  const parts = [modeText(lastFrame) || c.mode, c.pace, c.robot];
  if (c.width) parts.push(c.width + "×" + c.height + " @ " + c.fps + " fps");
  $("mode").textContent = parts.filter(Boolean).join(" · ");
}
function showSummary(s) {
  summary = s; const c = s.config || {}, d = s.detection || {}, ik = s.ik || {}, can = s.can || {};
  $("scene").textContent = (c.scene || "").split("/").pop();
  modeLine();
  kv($("run"), [["frames", s.frames], ["deadline misses", "<span class='" + (s.deadline_misses ? "bad" : "ok") + "'>" + s.deadline_misses + "</span>"],
    ["frames dropped", d.frames_dropped], ["allocations after start-up", s.allocations_after_freeze], ["elapsed", fmt(c.elapsed_s) + " s"]]);
  kv($("detect"), [["frames with base", d.frames_with_base], ["frames with sensor", d.frames_with_sensor],
    ["markers detected", d.markers_detected], ["jumps rejected", d.jumps_rejected], ["IK solves", ik.solves], ["IK ok", ik.ok],
    ["out of reach", ik.out_of_reach], ["not converged", ik.not_converged], ["singular", ik.singular]]);
  const nb = $("nodes").tBodies[0]; nb.innerHTML = "";
  (can.node_states || []).forEach(n => { const r = nb.insertRow(); r.innerHTML = "<td>" + n.id + "</td><td>" + esc(n.state) + "</td><td class='" + (n.heartbeat_lost ? "bad'>lost" : "ok'>ok") + "</td>"; });
  kv($("can"), Object.entries(can).filter(([k]) => k !== "node_states").map(([k, v]) => [k.replace(/_/g, " "), fmt(v, 3)]));
  stageRows();
}
function poll() {
  fetch("/api/summary" + q).then(r => r.json()).then(showSummary).catch(() => {});
  fetch("/api/status" + q).then(r => r.json()).then(st => { lastStatus = st; statusError = false; $("controls").hidden = !st.control;
    for (const b of document.querySelectorAll("#modectl button")) b.disabled = !(st.modes || []).includes(b.dataset.mode); })
    .catch(() => { statusError = true; });
}
function badge() {
  const b = $("badge"), st = lastStatus || {};
  if (statusError) { b.textContent = "disconnected"; b.className = "badge lost"; return; }
  b.textContent = st.ended ? "run ended" : st.paused ? "paused" : Date.now() - lastEventMs > 3000 ? "waiting" : "live";
  b.className = "badge" + (st.ended ? " ended" : st.paused ? " paused" : "");
}
$("video").src = "/stream.mjpg" + q;
$("video").onerror = () => setTimeout(() => { $("video").src = "/stream.mjpg" + q + (q ? "&" : "?") + "r=" + Date.now(); }, 2000);
const events = new EventSource("/events" + q);
events.onmessage = e => {
  const f = JSON.parse(e.data); lastFrame = f; lastEventMs = Date.now();
  for (const [n, v] of Object.entries(f.stages_us || {})) { const h = history[n] || (history[n] = []); h.push(v); if (h.length > kHistory) h.shift(); }
};
setInterval(() => { badge(); if (lastFrame) { showFrame(lastFrame); stageRows(); modeLine(); } }, 250);
setInterval(poll, 1000); poll();
for (const a of ["pause", "resume", "repick"]) $(a).onclick = () => fetch("/api/control/" + a, {method: "POST", headers: {Authorization: "Bearer " + token}}).then(poll);
for (const b of document.querySelectorAll("#modectl button")) b.onclick = () =>
  fetch("/api/control/mode", {method: "POST", headers: {Authorization: "Bearer " + token}, body: b.dataset.mode})
    .then(r => r.json()).then(j => { $("modemsg").textContent = j.error || ""; poll(); });
</script></body></html>
)arkinpage";

}  // namespace arkin::hal
