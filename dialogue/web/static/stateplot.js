// The robot's internal state over time (a live version of the paper's Figure 6): cumulative DoP
// (with each utterance's DoP as a dot), navigation speed (max_vel_xy), head pitch, voice pitch,
// and the LED colour as a band; visitor turns are dashed lines labelled with their act.
"use strict";

const PANELS = [
  {key: "dop_sum", label: "cumulative DoP", min: -5, max: 5, color: "#6a1b9a", fmt: v => v.toFixed(0)},
  {key: "speed", label: "nav speed m/s", min: 0.1, max: 0.6, color: "#1565c0", fmt: v => v.toFixed(2)},
  {key: "head", label: "head pitch rad (+ down)", min: -0.35, max: 0.35, color: "#ef6c00", fmt: v => v.toFixed(2)},
  {key: "voice", label: "voice pitch", min: 0.9, max: 1.3, color: "#2e7d32", fmt: v => v.toFixed(2)},
];
const MAX_SAMPLES = 4000;

class StatePlot {
  constructor(canvas) {
    this.canvas = canvas;
    this.ctx = canvas.getContext("2d");
    this.samples = [];   // {t, dop_sum, speed, head, voice, led}
    this.turns = [];     // {t, act, dop}
    this.t0 = performance.now() / 1000;
  }

  now() { return performance.now() / 1000 - this.t0; }

  // one sample per poll (only when something changed, plus one every 2 s so the line runs on)
  add(state) {
    if (!state || !state.actuators) return;
    const a = state.actuators;
    const s = {t: this.now(), dop_sum: state.dop_sum, speed: a.max_vel_xy, head: a.head_pitch,
               voice: a.voice_pitch, led: a.led_rgb};
    const last = this.samples[this.samples.length - 1];
    const same = last && PANELS.every(p => last[p.key] === s[p.key]);
    if (same && s.t - last.t < 2) return;
    this.samples.push(s);
    if (this.samples.length > MAX_SAMPLES) this.samples.splice(0, this.samples.length - MAX_SAMPLES);
  }

  addTurn(act, dop) {
    this.turns.push({t: this.now(), act: act || "?", dop: dop});
    if (this.turns.length > 500) this.turns.shift();
  }

  draw() {
    const ctx = this.ctx, W = this.canvas.width, H = this.canvas.height;
    const left = 58, right = 10, top = 8, band = 16, bottom = 32;
    const gap = 6, ph = (H - top - bottom - band - gap * PANELS.length) / PANELS.length;
    ctx.clearRect(0, 0, W, H);
    ctx.fillStyle = "#fff"; ctx.fillRect(0, 0, W, H);
    const tEnd = Math.max(this.now(), 10);
    const tStart = Math.max(0, Math.min(this.samples.length ? this.samples[0].t : 0, tEnd - 10));
    const x = t => left + (t - tStart) / (tEnd - tStart) * (W - left - right);
    ctx.font = "11px system-ui, sans-serif";
    PANELS.forEach((p, i) => {
      const y0 = top + i * (ph + gap);
      const y = v => y0 + ph - (Math.max(p.min, Math.min(p.max, v)) - p.min) / (p.max - p.min) * ph;
      ctx.strokeStyle = "#d5dbe1"; ctx.lineWidth = 1;
      ctx.strokeRect(left, y0, W - left - right, ph);
      ctx.fillStyle = "#5b6773";
      ctx.fillText(p.fmt(p.max), 4, y0 + 10);
      ctx.fillText(p.fmt(p.min), 4, y0 + ph - 2);
      ctx.fillStyle = p.color;
      ctx.fillText(p.label, left + 4, y0 + 11);
      if (p.key === "dop_sum") {     // zero line and the utterances' own DoP
        ctx.strokeStyle = "#eceff1"; ctx.beginPath(); ctx.moveTo(left, y(0)); ctx.lineTo(W - right, y(0)); ctx.stroke();
        for (const turn of this.turns) {
          if (!Number.isFinite(turn.dop) || turn.t < tStart) continue;
          ctx.fillStyle = turn.dop > 0.33 ? "#2e7d32" : turn.dop < -0.33 ? "#c62828" : "#90a4ae";
          ctx.beginPath(); ctx.arc(x(turn.t), y(turn.dop * 5), 3, 0, 2 * Math.PI); ctx.fill();
        }
      }
      if (!this.samples.length) return;
      ctx.strokeStyle = p.color; ctx.lineWidth = 2;
      ctx.beginPath();
      let prev = null;
      for (const s of this.samples) {     // steps: a value holds until the next change
        const u = x(s.t), v = y(s[p.key]);
        if (prev === null) ctx.moveTo(u, v); else { ctx.lineTo(u, prev); ctx.lineTo(u, v); }
        prev = v;
      }
      ctx.lineTo(x(tEnd), prev);
      ctx.stroke();
      const last = this.samples[this.samples.length - 1];
      ctx.fillStyle = p.color;
      ctx.fillText(p.fmt(last[p.key]), W - right - 34, y0 + 11);
    });
    const yb = top + PANELS.length * (ph + gap);       // LED colour band
    this.samples.forEach((s, i) => {
      const next = this.samples[i + 1];
      ctx.fillStyle = cssRgb(s.led);
      const u0 = x(s.t), u1 = next ? x(next.t) : x(tEnd);
      ctx.fillRect(u0, yb, Math.max(1, u1 - u0), band);
    });
    ctx.strokeStyle = "#999"; ctx.strokeRect(left, yb, W - left - right, band);
    ctx.fillStyle = "#5b6773"; ctx.fillText("LED", 4, yb + 12);
    ctx.setLineDash([3, 3]); ctx.strokeStyle = "#90a4ae"; ctx.lineWidth = 1;
    for (const turn of this.turns) {
      if (turn.t < tStart) continue;
      const u = x(turn.t);
      ctx.beginPath(); ctx.moveTo(u, top); ctx.lineTo(u, yb + band); ctx.stroke();
    }
    ctx.setLineDash([]);
    ctx.fillStyle = "#37474f";
    for (const turn of this.turns.slice(-8)) {
      if (turn.t >= tStart) ctx.fillText(turn.act, x(turn.t) + 2, H - 17);
    }
    ctx.fillStyle = "#5b6773";
    ctx.fillText(`${tStart.toFixed(0)} s`, left, H - 3);
    ctx.fillText(`${tEnd.toFixed(0)} s (wall)`, W - right - 70, H - 3);
  }
}
