// The operator page: polls /web/live (robot, state, goal, scan, obstacles, utterances, chat) a
// few times a second, redraws the map and the state plot, runs the visitor chat, plays the
// robot's voice, and sends operator commands through the page's proxy of the robot API.
"use strict";

const POLL_MS = 250;
const TELEOP_MS = 100;            // move_toward resend period while a teleop key/button is held
const API = "/api/v1";
const $ = id => document.getElementById(id);

const mapView = new MapView($("map"));
const plot = new StatePlot($("plot"));
const ui = {speechAfter: null, chatAfter: 0, live: null, clickMode: "goal", polling: false, audioQueue: [],
            playing: false, chatBusy: false};
ui.map = mapView; ui.plot = plot;
window.polinav = ui;              // for tests and the console

async function api(method, path, body) {
  const opts = {method, headers: {}};
  if (body !== undefined) { opts.headers["Content-Type"] = "application/json"; opts.body = JSON.stringify(body); }
  const r = await fetch(API + path, opts);
  let data = null;
  try { data = await r.json(); } catch (e) { /* not JSON */ }
  if (!r.ok) {
    const msg = (data && data.error && data.error.message) || `${method} ${path}: HTTP ${r.status}`;
    throw new Error(msg);
  }
  return data;
}

function say(msg, isError = true) {
  const el = $("op-msg");
  el.textContent = msg || "";
  el.style.color = isError ? "#b03a2e" : "#2e7d32";
}

async function command(method, path, body, okText) {
  try {
    const data = await api(method, path, body);
    if (okText) say(okText, false);
    return data;
  } catch (e) {
    say(e.message);
    return null;
  }
}

// --- map ------------------------------------------------------------------------------------
async function loadMap() {
  const meta = await api("GET", "/map");
  const img = new Image();
  await new Promise((resolve, reject) => { img.onload = resolve; img.onerror = () => reject(new Error("map image")); img.src = API + "/map/grid.png"; });
  mapView.setMap(meta, img);
  const places = $("places");
  places.innerHTML = "";
  for (const loc of meta.locations) {
    const b = document.createElement("button");
    b.textContent = loc.name.replace(/ department$/i, "");
    b.title = loc.description || loc.name;
    b.dataset.location = loc.id;
    b.onclick = () => command("POST", "/navigation/goals", {location_id: loc.id}, `going to ${loc.name}`);
    places.appendChild(b);
  }
}

$("map").addEventListener("click", async ev => {
  if (!mapView.meta) return;
  const [x, y] = mapView.eventToWorld(ev);
  if (ui.clickMode === "goal") {
    const pose = ui.live && ui.live.robot ? ui.live.robot.pose : {x, y};
    const theta = Math.atan2(y - pose.y, x - pose.x);
    await command("POST", "/navigation/goals", {x, y, theta}, `goal (${x.toFixed(2)}, ${y.toFixed(2)})`);
  } else if (ui.clickMode === "box") {
    await command("POST", "/sim/obstacles", {x, y, size_x: 0.5, size_y: 0.5}, `box at (${x.toFixed(2)}, ${y.toFixed(2)})`);
  } else {
    const boxes = (ui.live && ui.live.obstacles) || [];
    const hit = boxes.find(b => Math.abs(b.x - x) <= b.size_x / 2 + 0.1 && Math.abs(b.y - y) <= b.size_y / 2 + 0.1);
    if (hit) await command("DELETE", `/sim/obstacles/${hit.id}`, undefined, `box ${hit.id} removed`);
    else say("no box there");
  }
});

for (const radio of document.querySelectorAll("input[name=click]")) {
  radio.addEventListener("change", () => {
    ui.clickMode = radio.value;
    $("click-mode-name").textContent = {goal: "send the robot there", box: "add a 0.5 m box", remove: "remove the box"}[radio.value];
  });
}

$("clear-boxes").onclick = async () => {
  for (const b of (ui.live && ui.live.obstacles) || []) await command("DELETE", `/sim/obstacles/${b.id}`);
  say("boxes cleared", false);
};

// --- stop and teleop --------------------------------------------------------------------------
const MOVES = {forward: [1, 0, 0], backward: [-1, 0, 0], left: [0, 1, 0], right: [0, -1, 0],
               "turn-left": [0, 0, 1], "turn-right": [0, 0, -1]};
const KEYS = {ArrowUp: "forward", w: "forward", ArrowDown: "backward", s: "backward", ArrowLeft: "left", a: "left",
              ArrowRight: "right", d: "right", q: "turn-left", e: "turn-right"};
const held = new Set();
let teleopTimer = null;

function stopRobot() {
  held.clear(); updateTeleop();
  return command("POST", "/motion/stop", {}, "stopped");
}
$("stop").onclick = stopRobot;

function teleopVector() {
  const k = parseFloat($("teleop-speed").value);
  const v = [0, 0, 0];
  for (const m of held) MOVES[m].forEach((c, i) => { v[i] += c; });
  return v.map(c => Math.max(-1, Math.min(1, c * k)));
}

function sendTeleop() {
  const [vx, vy, wz] = teleopVector();
  return api("POST", "/motion/move_toward", {vx, vy, wz}).catch(e => say(e.message));
}

function updateTeleop() {
  document.querySelectorAll(".pad button").forEach(b => b.classList.toggle("held", held.has(b.dataset.move)));
  if (held.size && !teleopTimer) {
    sendTeleop();
    teleopTimer = setInterval(sendTeleop, TELEOP_MS);
  } else if (!held.size && teleopTimer) {
    clearInterval(teleopTimer); teleopTimer = null;
    api("POST", "/motion/move_toward", {vx: 0, vy: 0, wz: 0}).catch(e => say(e.message));
  }
}

document.querySelectorAll(".pad button").forEach(b => {
  const down = ev => { ev.preventDefault(); b.setPointerCapture && ev.pointerId !== undefined && b.setPointerCapture(ev.pointerId); held.add(b.dataset.move); updateTeleop(); };
  const up = () => { held.delete(b.dataset.move); updateTeleop(); };
  b.addEventListener("pointerdown", down);
  b.addEventListener("pointerup", up);
  b.addEventListener("pointercancel", up);
  b.addEventListener("lostpointercapture", up);
});

function typing(ev) { return ev.target && (ev.target.tagName === "INPUT" && ev.target.type === "text" || ev.target.id === "chat-input"); }
document.addEventListener("keydown", ev => {
  if (typing(ev)) { if (ev.key === "Escape") stopRobot(); return; }
  if (ev.key === " " || ev.key === "Escape") { ev.preventDefault(); stopRobot(); return; }
  const move = KEYS[ev.key.length === 1 ? ev.key.toLowerCase() : ev.key];
  if (move) { ev.preventDefault(); if (!held.has(move)) { held.add(move); updateTeleop(); } }
});
document.addEventListener("keyup", ev => {
  const move = KEYS[ev.key.length === 1 ? ev.key.toLowerCase() : ev.key];
  if (move && held.has(move)) { held.delete(move); updateTeleop(); }
});
window.addEventListener("blur", () => { if (held.size) { held.clear(); updateTeleop(); } });
$("teleop-speed").oninput = () => { $("teleop-speed-val").textContent = parseFloat($("teleop-speed").value).toFixed(2); };

// --- chat ---------------------------------------------------------------------------------------
function addMsg(cls, who, text, extra) {
  const log = $("chat-log");
  const div = document.createElement("div");
  div.className = `msg ${cls}`;
  if (who) { const w = document.createElement("span"); w.className = "who"; w.textContent = who; div.appendChild(w); }
  div.appendChild(document.createTextNode(text));
  if (extra) div.appendChild(extra);
  log.appendChild(div);
  log.scrollTop = log.scrollHeight;
  return div;
}

function nluLine(rec) {
  const d = document.createElement("div");
  d.className = "nlu";
  const slots = Object.entries(rec.slots || {}).map(([k, v]) => `${k}=${v}`).join(", ") || "none";
  const cls = rec.politeness > 0 ? "polite" : rec.politeness < 0 ? "impolite" : "neutral";
  const dop = Number(rec.dop);
  d.innerHTML = `act <code></code> · slots <code></code> · DoP <b class="${dop > 0 ? "dop-pos" : dop < 0 ? "dop-neg" : ""}">${dop >= 0 ? "+" : ""}${dop.toFixed(2)}</b> (${cls})` +
    (rec.state ? ` · Σ ${rec.state.dop_sum}` : "");
  d.querySelectorAll("code")[0].textContent = rec.act;
  d.querySelectorAll("code")[1].textContent = slots;
  d.dataset.act = rec.act;
  return d;
}

function showRecord(rec) {
  if (rec.type === "turn") {
    addMsg("user", "visitor:", rec.user, nluLine(rec));
    plot.addTurn(rec.act, rec.dop);
    for (const r of rec.responses) addMsg("robot", "pepper:", r);
    if (rec.state) plot.add(rec.state);
  } else if (rec.type === "event") {
    if (rec.event === "progress") {
      const d = rec.distance_remaining, eta = rec.eta_s;
      $("chat-status").textContent = `${rec.location || "moving"}: ${Number.isFinite(d) ? d.toFixed(1) + " m to go" : "moving"}` +
        (Number.isFinite(eta) ? `, ETA ${eta.toFixed(0)} s` : "");
      return;
    }
    $("chat-status").textContent = "";
    addMsg("event", "", `[${rec.event}${rec.reason ? ": " + rec.reason : ""}]`);
    for (const r of rec.responses) addMsg("robot", "pepper:", r);
  } else if (rec.type === "session") {
    addMsg("event", "", `[new visitor — ${rec.connected ? "robot state reset" : "robot not connected"}]`);
  }
}

$("chat-form").addEventListener("submit", async ev => {
  ev.preventDefault();
  const input = $("chat-input"), text = input.value.trim();
  if (!text || ui.chatBusy) return;
  ui.chatBusy = true; $("chat-send").disabled = true;
  input.value = "";
  unlockAudio();
  try {
    const r = await fetch("/chat/turn", {method: "POST", headers: {"Content-Type": "application/json"}, body: JSON.stringify({text})});
    const rec = await r.json();
    if (!r.ok) throw new Error(rec.error ? rec.error.message : `HTTP ${r.status}`);
    if (rec.seq > ui.chatAfter) { ui.chatAfter = rec.seq; showRecord(rec); }
  } catch (e) {
    addMsg("event", "", `[chat error: ${e.message}]`);
  } finally {
    ui.chatBusy = false; $("chat-send").disabled = false; input.focus();
  }
});

$("new-visitor").onclick = async () => {
  try {
    const r = await fetch("/chat/reset", {method: "POST"});
    const rec = await r.json();
    if (!r.ok) throw new Error(rec.error ? rec.error.message : `HTTP ${r.status}`);
  } catch (e) { addMsg("event", "", `[chat error: ${e.message}]`); }
};

// --- the robot's voice ------------------------------------------------------------------------
let audioUnlocked = false;
function unlockAudio() { audioUnlocked = true; }
document.addEventListener("pointerdown", unlockAudio, {once: true});

function queueSpeech(speech) {
  $("voice-mode").textContent = speech.voice;
  for (const u of speech.utterances) {
    ui.speechAfter = Math.max(ui.speechAfter, u.id);
    if (u.audio_url && $("voice-on").checked) ui.audioQueue.push(u);
  }
  playNext();
}

function playNext() {
  if (ui.playing || !ui.audioQueue.length) return;
  const u = ui.audioQueue.shift();
  const audio = new Audio(u.audio_url);      // same path through this page's proxy
  ui.playing = true;
  ui.lastPlayed = u.id;
  const done = () => { ui.playing = false; playNext(); };
  audio.onended = done;
  audio.onerror = done;
  audio.play().catch(() => { done(); });
}

// --- live loop -------------------------------------------------------------------------------------
function readout(state) {
  if (!state) return;
  const a = state.actuators;
  $("r-dop").textContent = `${state.dop_sum >= 0 ? "+" : ""}${state.dop_sum} (${state.politeness || ""})`;
  $("r-speed").textContent = `${a.max_vel_xy.toFixed(2)} m/s`;
  $("r-head").textContent = `${a.head_pitch.toFixed(2)} rad`;
  $("r-voice").textContent = a.voice_pitch.toFixed(2);
  $("r-led").style.background = cssRgb(a.led_rgb);
}

function goalLine(goal) {
  if (!goal) return "no goal";
  const t = goal.target || {};
  const where = t.location_id || (Number.isFinite(t.x) ? `(${t.x.toFixed(1)}, ${t.y.toFixed(1)})` : goal.kind);
  const d = Number.isFinite(goal.distance_remaining) ? `${goal.distance_remaining.toFixed(1)} m to go` : "";
  const eta = Number.isFinite(goal.eta_s) ? `, ETA ${goal.eta_s.toFixed(0)} s` : "";
  return `goal ${goal.id} → ${where}: ${goal.status} ${d}${eta}`;
}

async function poll() {
  if (ui.polling) return;
  ui.polling = true;
  try {
    const params = new URLSearchParams({speech_after: ui.speechAfter ?? 0, chat_after: ui.chatAfter});
    const r = await fetch(`/web/live?${params}`);
    const live = await r.json();
    ui.live = live;
    $("conn").textContent = live.connected ? "robot connected" : "robot not connected";
    $("conn").className = `badge ${live.connected ? "on" : "off"}`;
    if (!live.connected) { say(live.error || "robot not connected"); }
    else if ($("op-msg").textContent.startsWith("robot not connected") || $("op-msg").textContent === live.error) say("");
    if (live.connected && !mapView.meta) await loadMap().catch(e => say(`map: ${e.message}`));
    if (live.robot) $("mode").textContent = `mode ${live.robot.mode}${live.robot.moving ? " · moving" : ""}`;
    if (live.speech) {
      if (ui.speechAfter === null) {          // first poll: do not replay what was said before the page opened
        ui.speechAfter = Math.max(0, ...live.speech.utterances.map(u => u.id));
        $("voice-mode").textContent = live.speech.voice;
      } else queueSpeech(live.speech);
    }
    for (const rec of live.chat || []) {
      if (rec.seq > ui.chatAfter) { ui.chatAfter = rec.seq; showRecord(rec); }
    }
    if (live.chat_status && !live.chat_status.ready) {
      $("chat-input").disabled = true;
      $("chat-input").placeholder = live.chat_status.error || "chat unavailable";
    }
    if (live.state) { plot.add(live.state); readout(live.state); }
    $("goal-line").textContent = goalLine(live.goal);
    mapView.draw(live);
    plot.draw();
  } catch (e) {
    $("conn").textContent = "page server not reachable";
    $("conn").className = "badge off";
  } finally {
    ui.polling = false;
  }
}

fetch("/web/config").then(r => r.json()).then(cfg => {
  if (cfg.chat === null) { $("chat-input").disabled = true; $("chat-input").placeholder = "chat disabled (--no-chat)"; }
}).catch(() => {});
poll();
setInterval(poll, POLL_MS);
