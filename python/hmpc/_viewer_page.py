"""The replay page's CSS, body and script (hmpc/viewer.py fills in the data).

The script reads two elements the page carries: #hmpc-meta (JSON: the
robot's parts, each run's metadata and array references) and #hmpc-bin
(base64 of the gzip of every array, each reference [dtype, byte offset,
element count]). It builds one MeshCat viewer per run, all driven by one
clock. window.hmpcView is the page's handle for scripts and tests:
ready (true once the scene is built and drawn), readyMs (performance.now()
then: ms since the navigation started), duration (s), time (s),
setTime(t), play(), pause(), stats() ({panes, meshes, triangles drawn}).
A URL hash "#t=SECONDS" opens the page at that time.
"""

CSS = r"""
html, body { margin: 0; height: 100%; font: 13px/1.35 system-ui, sans-serif; color: #1d232b;
  background: #eef1f4; }
body { display: flex; flex-direction: column; }
header { padding: 6px 12px; background: #fff; border-bottom: 1px solid #cfd6de; }
header h1 { font-size: 15px; margin: 0; }
header .sub { color: #56606b; }
header .legend { color: #56606b; font-size: 12px; }
header summary { cursor: pointer; }
.banner { margin: 4px 0 0; padding: 3px 8px; border-radius: 3px; }
.banner.warn { background: #fff1c2; border: 1px solid #e0b400; }
.banner.note { background: #e8eef6; border: 1px solid #b8c6d8; }
#hmpc-error { background: #ffd9d6; border: 1px solid #c62828; padding: 6px 12px; }
#panes { flex: 1; display: grid; gap: 4px; padding: 4px; min-height: 0; }
.pane { display: flex; flex-direction: column; min-height: 0; min-width: 0;
  background: #dde3e9; border: 2px solid var(--c); border-radius: 4px; overflow: hidden; }
.pane .view { position: relative; flex: 1; min-height: 0; }
.pane .scene { position: absolute; inset: 0; }
.hud { padding: 3px 8px 4px; background: #fff; font-size: 12px;
  font-variant-numeric: tabular-nums; border-top: 1px solid #cfd6de; }
.hud .line > span { margin-right: 12px; display: inline-block; white-space: nowrap; }
.hud .name { font-weight: 600; font-size: 13px; }
.hud .name::before { content: ""; display: inline-block; width: 10px; height: 10px;
  margin-right: 5px; background: var(--c); border-radius: 2px; }
.hud .st { font-weight: 600; }
.hud .st.s1 { color: #b34700; } .hud .st.s2 { color: #c62828; }
.hud .over { color: #8a6d00; }
.joints { margin-top: 2px; display: flex; flex-wrap: wrap; gap: 1px 10px; font-size: 11px; }
.joint { display: flex; align-items: center; gap: 4px; }
.joint .v { min-width: 34px; text-align: right; }
.track { position: relative; height: 7px; background: #d5dbe1; border-radius: 3px;
  width: 60px; }
.track .dot { position: absolute; top: -2px; width: 5px; height: 11px; margin-left: -2px;
  border-radius: 2px; background: #2ca02c; }
#controls { display: flex; align-items: center; gap: 10px; padding: 6px 12px; background: #fff;
  border-top: 1px solid #cfd6de; }
#play { width: 64px; font-size: 13px; }
#timeline { flex: 1; position: relative; }
#time { width: 100%; margin: 0; }
.strip { position: relative; height: 7px; margin: 1px 0; background: #f1f3f5; }
.strip .ev { position: absolute; top: 0; height: 7px; min-width: 2px; cursor: pointer; }
.ev.fallback { background: #e65100; } .ev.rejected_state { background: #111; }
.ev.phase { background: #1f4e9e; width: 2px; }
#clock { min-width: 150px; font-variant-numeric: tabular-nums; }
"""

BODY = r"""
<header>
  <h1 id="hmpc-title">hmpc replay</h1>
  <div class="sub" id="hmpc-sub"></div>
  <details class="legend"><summary>How to read this page</summary>Black dashed: the reference path; solid, in the controller's colour:
  the end-effector path up to the shown time. Teal capsules: links without a mesh. Rings on
  the joint axes: the joint's distance to its nearer limit, green mid-range, yellow, red at
  the limit (bars: position in the range). Timeline: orange = fallback steps, black =
  rejected states, blue = phase changes (click one to go there). Space: play/pause;
  arrows: one frame. Drag in a scene to turn the camera, scroll to zoom.</details>
  <div id="hmpc-banners"></div>
</header>
<div id="hmpc-error" hidden></div>
<div id="panes"></div>
<div id="controls">
  <button id="play" type="button">&#9654; play</button>
  <div id="timeline"><div id="strips"></div>
    <input id="time" type="range" min="0" max="1" step="any" value="0"
           aria-label="time (s)"></div>
  <span id="clock">t = 0.00 s</span>
  <label>speed <select id="speed">
    <option value="0.1">0.1x</option><option value="0.25">0.25x</option>
    <option value="0.5">0.5x</option><option value="1" selected>1x</option>
    <option value="2">2x</option><option value="4">4x</option><option value="8">8x</option>
  </select></label>
  <label title="move every pane's camera together"><input id="link" type="checkbox" checked>
    linked cameras</label>
</div>
"""

JS = r"""
"use strict";
(function () {
const TYPES = {float32: Float32Array, float64: Float64Array, uint8: Uint8Array,
               uint16: Uint16Array, uint32: Uint32Array};
const $ = (id) => document.getElementById(id);

function fail(e) {
  const box = $("hmpc-error");
  box.hidden = false;
  box.textContent = "The replay could not be built: " + (e && e.message ? e.message : e);
  console.error("hmpc view: " + (e && e.stack ? e.stack : e));
}

async function inflate(b64) {
  const s = atob(b64);
  const bytes = new Uint8Array(s.length);
  for (let i = 0; i < s.length; i++) bytes[i] = s.charCodeAt(i);
  const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("gzip"));
  return await new Response(stream).arrayBuffer();
}

function hex(c) { return new MeshCat.THREE.Color(c); }

// Distance to the nearer limit as a fraction of half the range: 1 in the
// middle, 0 at (or beyond) a limit; 1 for an unbounded joint.
function margin(q, lo, hi) {
  if (lo === null || hi === null || !(hi > lo)) return 1;
  return Math.max(0, Math.min(1, Math.min(q - lo, hi - q) / (0.5 * (hi - lo))));
}
// Green (1) -> yellow (0.5) -> red (0).
function marginColour(m, out) {
  const r = m < 0.5 ? 1 : 2 * (1 - m), g = m < 0.5 ? 2 * m : 1;
  out.setRGB(0.15 + 0.8 * r, 0.15 + 0.7 * g, 0.12);
  return out;
}

class Replay {
  constructor(meta, bin) {
    this.meta = meta;
    this.bin = bin;
    this.THREE = MeshCat.THREE;
    this.geometries = {};
    for (const [id, m] of Object.entries(meta.meshes)) this.geometries[id] = this.meshGeometry(m);
    this.duration = Math.max(...meta.runs.map((r) => r.t_end));
    this.time = 0;
    this.speed = 1;
    this.playing = false;
    this.ready = false;
    this.panes = meta.runs.map((run, i) => new Pane(this, run, i));
    for (const p of this.panes) {  // once every pane is in the layout
      p.viewer.set_3d_pane_size();
      p.frame(meta.bounds);
    }
    this.linkCameras();
    this.controls();
  }
  arr(ref) { return ref ? new TYPES[ref[0]](this.bin, ref[1], ref[2]) : null; }
  meshGeometry(m) {
    const T = this.THREE, qp = this.arr(m.pos), pos = new Float32Array(qp.length);
    for (let i = 0; i < qp.length; i += 3)
      for (let a = 0; a < 3; a++) pos[i + a] = m.lo[a] + (qp[i + a] / 65535) * m.span[a];
    const g = new T.BufferGeometry();
    g.setAttribute("position", new T.BufferAttribute(pos, 3));
    if (m.idx) g.setIndex(new T.BufferAttribute(this.arr(m.idx), 1));
    g.computeVertexNormals();
    m.groups.forEach((gr, k) => g.addGroup(gr[0], gr[1], k));
    g.computeBoundingSphere();
    return g;
  }
  controls() {
    const slider = $("time");
    slider.max = String(this.duration);
    slider.step = String(Math.max(1e-4, Math.min(...this.panes.map((p) => p.dt))));
    slider.addEventListener("input", () => { this.pause(); this.setTime(+slider.value); });
    $("play").addEventListener("click", () => (this.playing ? this.pause() : this.play()));
    $("speed").addEventListener("change", (e) => { this.speed = +e.target.value; });
    document.addEventListener("keydown", (e) => {
      if (e.target && e.target.tagName === "SELECT") return;
      if (e.code === "Space") { e.preventDefault(); this.playing ? this.pause() : this.play(); }
      const dt = this.panes[0].dt;
      if (e.code === "ArrowRight") { this.pause(); this.setTime(this.time + dt); }
      if (e.code === "ArrowLeft") { this.pause(); this.setTime(this.time - dt); }
    });
    const strips = $("strips");
    for (const pane of this.panes) {
      const strip = document.createElement("div");
      strip.className = "strip";
      strip.title = pane.run.controller;
      strip.style.borderLeft = "4px solid " + pane.run.colour;
      for (const [t0, t1, kind, what] of pane.run.events.slice(0, 2000)) {
        const ev = document.createElement("div");
        ev.className = "ev " + kind;
        ev.style.left = (100 * t0 / this.duration) + "%";
        if (kind !== "phase") ev.style.width = Math.max(0, 100 * (t1 - t0) / this.duration) + "%";
        ev.title = pane.run.controller + ": " + (kind === "phase" ? "phase " + what
          : kind.replace("_", " ") + " x" + what) + " at t = " + t0.toFixed(3) + " s";
        ev.addEventListener("click", () => { this.pause(); this.setTime(t0); });
        strip.appendChild(ev);
      }
      strips.appendChild(strip);
    }
    let last = null;
    const tick = (now) => {
      if (this.playing && last !== null) {
        const t = this.time + ((now - last) / 1000) * this.speed;
        if (t >= this.duration) { this.setTime(this.duration); this.pause(); }
        else this.setTime(t);
      }
      last = now;
      requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
  }
  linkCameras() {
    let busy = false;
    for (const p of this.panes) {
      p.viewer.controls.addEventListener("change", () => {
        if (busy || !$("link").checked) return;
        busy = true;
        for (const o of this.panes) if (o !== p) {
          o.viewer.camera.position.copy(p.viewer.camera.position);
          o.viewer.camera.zoom = p.viewer.camera.zoom;
          o.viewer.controls.update();
          o.viewer.set_dirty();
        }
        busy = false;
      });
    }
  }
  play() {
    if (this.time >= this.duration) this.setTime(0);
    this.playing = true;
    $("play").innerHTML = "&#10074;&#10074; pause";
  }
  pause() { this.playing = false; $("play").innerHTML = "&#9654; play"; }
  setTime(t) {
    this.time = Math.max(0, Math.min(this.duration, Number.isFinite(t) ? t : 0));
    $("time").value = String(this.time);
    $("clock").textContent = "t = " + this.time.toFixed(2) + " / " + this.duration.toFixed(2) + " s";
    for (const p of this.panes) p.show(this.time);
  }
  stats() {
    return {panes: this.panes.length,
            meshes: this.panes.reduce((n, p) => n + p.meshCount, 0),
            triangles: this.panes.map((p) => p.viewer.renderer.info.render.triangles)};
  }
}

class Pane {
  constructor(replay, run, index) {
    const T = replay.THREE, meta = replay.meta;
    this.replay = replay;
    this.run = run;
    const el = document.createElement("div");
    el.className = "pane";
    el.style.setProperty("--c", run.colour);
    const view = document.createElement("div");
    view.className = "view";
    const scene = document.createElement("div");
    scene.className = "scene";
    view.appendChild(scene);
    el.appendChild(view);
    $("panes").appendChild(el);
    const viewer = new MeshCat.Viewer(scene);
    this.viewer = viewer;
    // Sized to its pane (MeshCat's default is the window's height).
    const size = viewer.set_3d_pane_size.bind(viewer);
    viewer.set_3d_pane_size = (w, h) =>
      size(w === undefined ? Math.max(1, scene.clientWidth) : w,
           h === undefined ? Math.max(1, scene.clientHeight) : h);
    viewer.set_property(["Background"], "top_color", [0.96, 0.97, 0.98]);
    viewer.set_property(["Background"], "bottom_color", [0.80, 0.83, 0.87]);
    this.t = replay.arr(run.t);
    this.n = this.t.length;
    this.dt = this.n > 1 ? (this.t[this.n - 1] - this.t[0]) / (this.n - 1) : 0.01;
    this.pos = replay.arr(run.pos);
    this.quat = replay.arr(run.quat);
    this.q = replay.arr(run.q);
    this.ep = replay.arr(run.ep);
    this.eo = replay.arr(run.eo);
    this.status = replay.arr(run.status);
    this.phase = replay.arr(run.phase);
    this.held = replay.arr(run.held);
    this.nb = meta.bodies;
    this.dof = meta.dof;
    // Bodies, and the parts fixed to them.
    this.bodies = [];
    for (let b = 0; b < this.nb; b++) {
      this.bodies.push(viewer.scene_tree.find(["hmpc", "robot", "b" + b]).object);
    }
    const arm = new T.MeshLambertMaterial({color: hex(meta.arm_colour)});
    this.meshCount = 0;
    meta.visuals.forEach((v, i) => {
      const path = ["hmpc", "robot", "b" + v.body, "v" + i];
      const obj = this.part(v, arm);
      if (!obj) return;
      viewer.set_object(path, obj);
      const node = viewer.scene_tree.find(path).object;
      node.position.set(v.p[0], v.p[1], v.p[2]);
      node.quaternion.set(v.q[0], v.q[1], v.q[2], v.q[3]);
    });
    // Joint rings, coloured every frame.
    this.rings = meta.markers.map((mk, j) => {
      const mat = new T.MeshLambertMaterial({color: 0x2ca02c});
      const g = new T.CylinderGeometry(mk.radius, mk.radius, mk.radius * 0.9, 28);
      const ring = new T.Mesh(g, mat);
      // CylinderGeometry runs along y: turn y onto the joint axis.
      ring.quaternion.setFromUnitVectors(new T.Vector3(0, 1, 0),
                                         new T.Vector3(...mk.axis).normalize());
      viewer.set_object(["hmpc", "robot", "b" + mk.body, "joint" + j], ring);
      return mat;
    });
    // Paths: the reference (dashed), the executed path (faint in full, solid to now).
    const line = (ref, mat) => {
      const g = new T.BufferGeometry();
      g.setAttribute("position", new T.BufferAttribute(replay.arr(ref), 3));
      const l = new T.Line(g, mat);
      l.computeLineDistances();
      return l;
    };
    viewer.set_object(["hmpc", "reference"], line(run.ref, new T.LineDashedMaterial(
      {color: 0x111111, dashSize: 0.006, gapSize: 0.004})));
    viewer.set_object(["hmpc", "path_full"], line(run.path, new T.LineBasicMaterial(
      {color: hex(run.colour), transparent: true, opacity: 0.25})));
    this.trail = line(run.path, new T.LineBasicMaterial({color: hex(run.colour)}));
    viewer.set_object(["hmpc", "path"], this.trail);
    const dot = (c, r) => new T.Mesh(new T.SphereGeometry(r, 16, 12),
                                     new T.MeshLambertMaterial({color: c}));
    this.refDot = dot(0x111111, 0.006);
    this.eeDot = dot(hex(run.colour), 0.008);
    viewer.set_object(["hmpc", "ref_now"], this.refDot);
    viewer.set_object(["hmpc", "ee_now"], this.eeDot);
    this.refPts = replay.arr(run.ref);
    this.eePts = replay.arr(run.path);
    this.hud(el);
    this.tmp = new T.Color();
    this.k = -1;
  }
  part(v, arm) {
    const T = this.replay.THREE, meta = this.replay.meta;
    const mat = (rgba) => new T.MeshLambertMaterial({
      color: rgba ? new T.Color(rgba[0], rgba[1], rgba[2]) : hex(meta.mesh_colour),
      transparent: !!rgba && rgba[3] < 1, opacity: rgba ? rgba[3] : 1});
    if (v.kind === "mesh") {
      const g = this.replay.geometries[v.mesh];
      const mats = meta.meshes[v.mesh].groups.map((gr) => mat(gr[2] || v.colour));
      this.meshCount++;
      return new T.Mesh(g, mats);
    }
    if (v.kind === "box") return new T.Mesh(new T.BoxGeometry(...v.size), mat(v.colour));
    if (v.kind === "sphere") return new T.Mesh(new T.SphereGeometry(v.radius, 20, 14), mat(v.colour));
    if (v.kind === "cylinder") {
      const m = new T.Mesh(new T.CylinderGeometry(v.radius, v.radius, v.length, 24), mat(v.colour));
      m.rotation.x = Math.PI / 2;  // URDF cylinders run along z
      const g = new T.Group();
      g.add(m);
      return g;
    }
    if (v.kind === "capsule") {
      const a = new T.Vector3(...v.a), b = new T.Vector3(...v.b);
      const len = a.distanceTo(b), g = new T.Group();
      const body = new T.Mesh(new T.CylinderGeometry(v.radius, v.radius, len, 20, 1, true), arm);
      body.position.copy(a).add(b).multiplyScalar(0.5);
      body.quaternion.setFromUnitVectors(new T.Vector3(0, 1, 0), b.clone().sub(a).normalize());
      g.add(body);
      for (const end of [a, b]) {
        const s = new T.Mesh(new T.SphereGeometry(v.radius, 20, 14), arm);
        s.position.copy(end);
        g.add(s);
      }
      return g;
    }
    return null;
  }
  frame(bounds) {
    // Orbit about the middle of everything the run shows, from the front-right,
    // above. MeshCat's orbit controls turn about the world origin, so the scene
    // (robot, paths, grid, axes) is shifted by minus that middle instead.
    const T = this.replay.THREE, v = this.viewer;
    const lo = new T.Vector3(...bounds[0]), hi = new T.Vector3(...bounds[1]);
    const c = lo.clone().add(hi).multiplyScalar(0.5);
    const r = Math.max(0.2, 0.5 * lo.distanceTo(hi));
    const shift = new T.Matrix4().makeTranslation(-c.x, -c.y, -c.z).toArray();
    for (const path of [["hmpc"], ["Axes"]]) v.set_transform(path, shift);
    // A floor grid of 0.1 m cells around the arm, in place of MeshCat's 20 m
    // one (whose lines reach behind the camera, which SwiftShader's WebGL
    // then leaves out).
    v.set_property(["Grid"], "visible", false);
    const cells = 2 * Math.ceil((1.2 * r) / 0.1);
    const grid = new T.GridHelper(cells * 0.1, cells, 0x8a939c, 0xb3bac1);
    grid.rotation.x = Math.PI / 2;
    grid.position.set(Math.round(c.x * 10) / 10, Math.round(c.y * 10) / 10, 0);
    v.set_object(["hmpc", "floor"], grid);
    // Far enough for a sphere of radius r to fit the pane's narrower side
    // (the vertical field of view is 75 deg).
    const el = v.dom_element, aspect = el.clientWidth / Math.max(1, el.clientHeight);
    const dist = (1.1 * r) / (Math.sin((37.5 * Math.PI) / 180) * Math.min(1, aspect));
    const d = new T.Vector3(1.0, 0.75, 0.45).normalize().multiplyScalar(dist);
    // The camera's parent is turned by +90 deg about x (MeshCat: z up): (x, y, z) -> (x, z, -y).
    v.camera.position.set(d.x, d.z, -d.y);
    v.controls.update();
  }
  hud(el) {
    // Below the scene: the run, the shown step, its errors, status and
    // phase, and each joint's position in its range.
    const run = this.run, meta = this.replay.meta;
    const h = document.createElement("div");
    h.className = "hud";
    const line = () => { const d = document.createElement("div"); d.className = "line"; h.appendChild(d); return d; };
    const span = (parent, cls) => { const s = document.createElement("span"); if (cls) s.className = cls; parent.appendChild(s); return s; };
    const l1 = line(), l2 = line();
    const name = span(l1, "name");
    name.textContent = run.controller + (run.completed === false ? " (did not complete)" : "");
    this.hStep = span(l1);
    this.hSt = span(l1, "st");
    this.hPhase = span(l1);
    this.hHeld = span(l1);
    this.hEp = span(l2);
    this.hEo = span(l2);
    this.hOver = span(l2, "over");
    const grid = document.createElement("div");
    grid.className = "joints";
    this.dots = [];
    this.qText = [];
    for (let j = 0; j < this.dof; j++) {
      const cell = document.createElement("span");
      cell.className = "joint";
      cell.title = meta.joint_names[j] + " [" + (run.q_min[j] === null ? "-inf" : run.q_min[j].toFixed(2)) +
        ", " + (run.q_max[j] === null ? "inf" : run.q_max[j].toFixed(2)) + "]";
      const lab = document.createElement("span");
      lab.textContent = "q" + j;
      const track = document.createElement("span");
      track.className = "track";
      const dot = document.createElement("span");
      dot.className = "dot";
      track.appendChild(dot);
      const val = document.createElement("span");
      val.className = "v";
      cell.append(lab, track, val);
      grid.appendChild(cell);
      this.dots.push(dot);
      this.qText.push(val);
    }
    h.appendChild(grid);
    el.appendChild(h);
  }
  index(t) {
    // The last frame at or before t.
    let lo = 0, hi = this.n - 1;
    if (t >= this.t[hi]) return hi;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (this.t[mid] <= t) lo = mid; else hi = mid - 1;
    }
    return lo;
  }
  show(t) {
    const k = this.index(t);
    const run = this.run, nb = this.nb;
    for (let b = 0; b < nb; b++) {
      const o = this.bodies[b], i3 = 3 * (k * nb + b), i4 = 4 * (k * nb + b);
      o.position.set(this.pos[i3], this.pos[i3 + 1], this.pos[i3 + 2]);
      o.quaternion.set(this.quat[i4], this.quat[i4 + 1], this.quat[i4 + 2], this.quat[i4 + 3]);
    }
    for (let j = 0; j < this.dof; j++) {
      const q = this.q[k * this.dof + j], lo = run.q_min[j], hi = run.q_max[j];
      const m = margin(q, lo, hi);
      marginColour(m, this.rings[j].color);
      const c = "#" + marginColour(m, this.tmp).getHexString();
      const dot = this.dots[j];
      dot.style.background = c;
      dot.style.left = (lo === null || hi === null ? 50 :
        100 * Math.max(0, Math.min(1, (q - lo) / (hi - lo)))) + "%";
      this.qText[j].textContent = q.toFixed(2);
    }
    this.trail.geometry.setDrawRange(0, k + 1);
    this.refDot.position.set(this.refPts[3 * k], this.refPts[3 * k + 1], this.refPts[3 * k + 2]);
    this.eeDot.position.set(this.eePts[3 * k], this.eePts[3 * k + 1], this.eePts[3 * k + 2]);
    const ep = this.ep, e = Math.hypot(ep[3 * k], ep[3 * k + 1], ep[3 * k + 2]);
    this.hStep.textContent = "t " + this.t[k].toFixed(2) + " s, step " + (k + 1) + "/" + this.n +
      (run.frames < run.steps ? " (every " + Math.ceil(run.steps / run.frames) + "th step)" : "");
    this.hEp.textContent = "|e_p| = " + e.toFixed(3) + " mm (x " + ep[3 * k].toFixed(3) +
      ", y " + ep[3 * k + 1].toFixed(3) + ", z " + ep[3 * k + 2].toFixed(3) + ")";
    if (this.eo) {
      const eo = this.eo;
      this.hEo.textContent = "|e_o| = " + Math.hypot(eo[3 * k], eo[3 * k + 1], eo[3 * k + 2]).toFixed(3) + " deg";
    }
    // The status column: 100 x ControlStatus + FallbackReason (a degraded
    // step's DeadlineAction).
    const code = Math.floor(this.status[k] / 100), reason = this.status[k] % 100;
    this.hSt.className = "st s" + code;
    const names = this.replay.meta.status_names, reasons = this.replay.meta.reason_names;
    let st = "status: " + (names[code] || String(code)).replace("_", " ");
    if (code === 1) st += " (" + (reasons[reason] || reason) + ")";
    const actions = this.replay.meta.deadline_names || [];
    if (code === 3) st += " (" + (actions[reason] || reason).replace(/_/g, " ") + ")";
    this.hSt.textContent = st;
    const ph = this.phase[k];
    this.hPhase.textContent = run.phases.length
      ? "phase: " + (run.phases[ph] !== undefined ? run.phases[ph] : ph) + " (" + (ph + 1) + " / " + run.phases.length + ")"
      : "";
    this.hHeld.textContent = this.held && run.phases.length > 1 ? "object: " + (this.held[k] ? "held" : "not held") : "";
    this.hOver.textContent = t > run.t_end + 1e-9 ? "the run ended at t = " + run.t_end.toFixed(2) + " s" : "";
    this.k = k;
    this.viewer.set_dirty();
  }
}

async function main() {
  try {
    const meta = JSON.parse($("hmpc-meta").textContent);
    $("hmpc-title").textContent = "hmpc replay: " + meta.robot + " on task " + meta.task;
    $("hmpc-sub").textContent = meta.runs.length + " run" + (meta.runs.length > 1 ? "s" : "") +
      " (" + meta.runs.map((r) => r.controller).join(", ") + "), " + meta.dof + " joints" +
      (meta.robot_file ? ", robot file " + meta.robot_file : "") +
      (meta.triangles ? ", meshes of " + meta.triangles + " triangles" : ", no meshes (capsules)");
    const banners = $("hmpc-banners");
    for (const [kind, list] of [["warn", meta.warnings], ["note", meta.notes]])
      for (const text of list) {
        const d = document.createElement("div");
        d.className = "banner " + kind;
        d.textContent = text;
        banners.appendChild(d);
      }
    const n = meta.runs.length;
    const cols = n <= 3 ? n : Math.ceil(Math.sqrt(n));
    $("panes").style.gridTemplateColumns = "repeat(" + cols + ", minmax(0, 1fr))";
    const bin = await inflate($("hmpc-bin").textContent.trim());
    const replay = new Replay(meta, bin);
    window.hmpcView = replay;
    for (const p of replay.panes) p.viewer.set_3d_pane_size();
    const m = /(?:^|[#&])t=([0-9.eE+-]+)/.exec(location.hash);
    replay.setTime(m ? parseFloat(m[1]) : 0);
    window.addEventListener("hashchange", () => {
      const h = /(?:^|[#&])t=([0-9.eE+-]+)/.exec(location.hash);
      if (h) replay.setTime(parseFloat(h[1]));
    });
    // Ready once every pane has drawn the first frame (MeshCat draws on its
    // next animation frame).
    requestAnimationFrame(() => requestAnimationFrame(() => {
      replay.readyMs = performance.now();
      replay.ready = true;
      document.body.dataset.ready = "1";
    }));
  } catch (e) {
    fail(e);
  }
}
main();
})();
"""
