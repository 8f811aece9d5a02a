// The live map: the occupancy grid (GET /map/grid.png, one pixel per cell, north up) drawn on a
// canvas with the departments, box obstacles, the current goal's path, the laser scan and the
// robot (filled with its LED colour, a heading line, and a gaze wedge whose length shows the
// head pitch: raised head = long wedge, lowered = short).
"use strict";

const ROBOT_RADIUS_M = 0.24;

class MapView {
  constructor(canvas) {
    this.canvas = canvas;
    this.ctx = canvas.getContext("2d");
    this.meta = null;      // GET /map
    this.image = null;     // the grid as an Image
    this.scale = 1;        // canvas pixels per cell
  }

  setMap(meta, image) {
    this.meta = meta;
    this.image = image;
    const maxW = 900, maxH = 700;
    this.scale = Math.min(maxW / meta.width, maxH / meta.height);
    this.canvas.width = Math.round(meta.width * this.scale);
    this.canvas.height = Math.round(meta.height * this.scale);
  }

  // map frame (metres) -> canvas pixels, and back (the map origin's yaw is taken as 0, as map_server does for drawing)
  toPx(x, y) {
    const m = this.meta, s = this.scale;
    return [(x - m.origin[0]) / m.resolution * s, (m.height - (y - m.origin[1]) / m.resolution) * s];
  }

  toWorld(u, v) {
    const m = this.meta, s = this.scale;
    return [m.origin[0] + (u / s) * m.resolution, m.origin[1] + (m.height - v / s) * m.resolution];
  }

  metres(d) { return d / this.meta.resolution * this.scale; }

  // a mouse event on the (CSS-scaled) canvas -> map frame
  eventToWorld(ev) {
    const r = this.canvas.getBoundingClientRect();
    const u = (ev.clientX - r.left) * this.canvas.width / r.width;
    const v = (ev.clientY - r.top) * this.canvas.height / r.height;
    return this.toWorld(u, v);
  }

  draw(live) {
    const ctx = this.ctx;
    if (!this.meta) return;
    ctx.imageSmoothingEnabled = false;
    ctx.drawImage(this.image, 0, 0, this.canvas.width, this.canvas.height);
    this.drawObstacles(live.obstacles || []);
    this.drawLocations(this.meta.locations || []);
    if (live.goal && live.goal.path) this.drawPath(live.goal);
    const robot = live.robot;
    if (!robot) return;
    if (live.scan) this.drawScan(live.scan, robot.pose);
    this.drawRobot(robot);
  }

  drawLocations(locations) {
    const ctx = this.ctx;
    ctx.font = "12px system-ui, sans-serif";
    for (const loc of locations) {
      const [u, v] = this.toPx(loc.x, loc.y);
      ctx.fillStyle = "#1f5fbf";
      ctx.beginPath(); ctx.arc(u, v, 5, 0, 2 * Math.PI); ctx.fill();
      ctx.strokeStyle = "#1f5fbf"; ctx.lineWidth = 2;
      ctx.beginPath(); ctx.moveTo(u, v);
      ctx.lineTo(u + 12 * Math.cos(loc.theta), v - 12 * Math.sin(loc.theta)); ctx.stroke();
      const label = loc.name.replace(/ department$/i, "");
      ctx.fillStyle = "rgba(255,255,255,.8)";
      const w = ctx.measureText(label).width;
      ctx.fillRect(u + 7, v - 20, w + 6, 16);
      ctx.fillStyle = "#123a75";
      ctx.fillText(label, u + 10, v - 8);
    }
  }

  drawObstacles(boxes) {
    const ctx = this.ctx;
    for (const b of boxes) {
      const [u0, v0] = this.toPx(b.x - b.size_x / 2, b.y + b.size_y / 2);
      ctx.fillStyle = "#8d5a2b";
      ctx.fillRect(u0, v0, this.metres(b.size_x), this.metres(b.size_y));
      ctx.strokeStyle = "#4a2d12"; ctx.lineWidth = 1;
      ctx.strokeRect(u0, v0, this.metres(b.size_x), this.metres(b.size_y));
    }
  }

  drawPath(goal) {
    const ctx = this.ctx, path = goal.path;
    if (path.length > 1) {
      ctx.strokeStyle = "#12a150"; ctx.lineWidth = 3; ctx.setLineDash([]);
      ctx.beginPath();
      path.forEach(([x, y], i) => { const [u, v] = this.toPx(x, y); i ? ctx.lineTo(u, v) : ctx.moveTo(u, v); });
      ctx.stroke();
    }
    const t = goal.target || {};
    const gx = t.map_x !== undefined ? t.map_x : t.x, gy = t.map_y !== undefined ? t.map_y : t.y;
    if (Number.isFinite(gx) && Number.isFinite(gy) && goal.kind === "navigate") {
      const [u, v] = this.toPx(gx, gy);
      ctx.strokeStyle = "#12a150"; ctx.lineWidth = 2;
      ctx.beginPath(); ctx.arc(u, v, 8, 0, 2 * Math.PI); ctx.stroke();
    }
  }

  drawScan(scan, pose) {
    const ctx = this.ctx;
    ctx.fillStyle = "rgba(220, 30, 30, .85)";
    const c = Math.cos(pose.theta), s = Math.sin(pose.theta);
    scan.ranges.forEach((r, i) => {
      if (r === null || !(r < scan.range_max)) return;
      const a = scan.angle_min + i * scan.angle_increment;
      const lx = r * Math.cos(a), ly = r * Math.sin(a);
      const [u, v] = this.toPx(pose.x + c * lx - s * ly, pose.y + s * lx + c * ly);
      ctx.fillRect(u - 2, v - 2, 4, 4);
    });
  }

  drawRobot(robot) {
    const ctx = this.ctx, p = robot.pose;
    const [u, v] = this.toPx(p.x, p.y);
    const rad = Math.max(6, this.metres(ROBOT_RADIUS_M));
    const head = robot.head || {yaw: 0, pitch: 0};
    // gaze wedge: where the head looks (yaw), long when raised (pitch < 0), short when lowered
    const gaze = this.metres(Math.max(0.35, Math.min(2.2, 1.0 - 3.0 * head.pitch)));
    const dir = p.theta + (head.yaw || 0);
    ctx.fillStyle = "rgba(255, 196, 0, .28)";
    ctx.beginPath(); ctx.moveTo(u, v);
    ctx.arc(u, v, rad + gaze, -dir - 0.4, -dir + 0.4); ctx.closePath(); ctx.fill();
    const rgb = (robot.leds && robot.leds.rgb) || [1, 1, 1];
    ctx.fillStyle = cssRgb(rgb);
    ctx.strokeStyle = "#111"; ctx.lineWidth = 2;
    ctx.beginPath(); ctx.arc(u, v, rad, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
    ctx.beginPath(); ctx.moveTo(u, v);
    ctx.lineTo(u + (rad + 6) * Math.cos(p.theta), v - (rad + 6) * Math.sin(p.theta)); ctx.stroke();
    ctx.font = "11px system-ui, sans-serif";
    ctx.fillStyle = "#111";
    const pitchTxt = `head ${head.pitch >= 0 ? "+" : ""}${head.pitch.toFixed(2)} rad ${head.pitch > 0.02 ? "↓" : head.pitch < -0.02 ? "↑" : ""}`;
    ctx.fillText(pitchTxt, u + rad + 4, v + rad + 12);
  }
}

function cssRgb(rgb) {
  return `rgb(${rgb.map(c => Math.round(255 * Math.max(0, Math.min(1, c)))).join(",")})`;
}
