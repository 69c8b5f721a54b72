/* viewer.js: the 3D shell of `twofold watch --serve`. Reads preview.glb (binary glTF 2.0, one
   node per strip, as twofold writes it) and draws it with plain WebGL 1: orbit, zoom and pan,
   layer toggles, an exploded view, and per-strip states for the assembly steps. Defines the
   global `ShellViewer`; app.js drives it. */
'use strict';

/* ---------- glTF ---------- */

/** The strips of a .glb: [{name, extras, color, tris (Float32Array, 3 floats a vertex,
    unindexed), lines (Float32Array or null)}], in node order. Handles what twofold writes:
    flat nodes, TRIANGLES and LINES primitives, float positions, uint8/16/32 indices. */
function parseGlb(buffer) {
  const dv = new DataView(buffer);
  if (buffer.byteLength < 20 || dv.getUint32(0, true) !== 0x46546c67) {
    throw new Error('preview.glb is not a binary glTF file');
  }
  let json = null, binStart = 0;
  for (let off = 12; off + 8 <= buffer.byteLength;) {
    const len = dv.getUint32(off, true), type = dv.getUint32(off + 4, true);
    if (type === 0x4e4f534a) json = JSON.parse(new TextDecoder().decode(new Uint8Array(buffer, off + 8, len)));
    else if (type === 0x004e4942) binStart = off + 8;
    off += 8 + len;
  }
  if (!json) throw new Error('preview.glb has no JSON chunk');

  const TYPES = { 5126: Float32Array, 5125: Uint32Array, 5123: Uint16Array, 5121: Uint8Array };
  const SIZES = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4 };
  const read = (index) => {
    const acc = json.accessors[index], view = json.bufferViews[acc.bufferView];
    const Type = TYPES[acc.componentType], n = SIZES[acc.type];
    const start = binStart + (view.byteOffset || 0) + (acc.byteOffset || 0);
    const stride = view.byteStride || n * Type.BYTES_PER_ELEMENT;
    if (stride === n * Type.BYTES_PER_ELEMENT) {
      // slice() copies, so the typed array is aligned whatever the offset
      return new Type(buffer.slice(start, start + acc.count * stride));
    }
    const out = new Type(acc.count * n);
    for (let i = 0; i < acc.count; i++) {
      out.set(new Type(buffer.slice(start + i * stride, start + i * stride + n * Type.BYTES_PER_ELEMENT)), i * n);
    }
    return out;
  };
  // positions gathered by an index list (or in order without one), plus the node's translation
  const gather = (prim, t) => {
    const pos = read(prim.attributes.POSITION);
    const idx = prim.indices !== undefined ? read(prim.indices) : null;
    const count = idx ? idx.length : pos.length / 3;
    const out = new Float32Array(count * 3);
    for (let i = 0; i < count; i++) {
      const v = idx ? idx[i] : i;
      out[i * 3] = pos[v * 3] + t[0]; out[i * 3 + 1] = pos[v * 3 + 1] + t[1]; out[i * 3 + 2] = pos[v * 3 + 2] + t[2];
    }
    return out;
  };

  const roots = json.scenes?.[json.scene || 0]?.nodes ?? json.nodes.map((_, i) => i);
  const strips = [];
  for (const ni of roots) {
    const node = json.nodes[ni];
    if (node.mesh === undefined) continue;
    const t = node.translation || [0, 0, 0];
    const strip = { name: node.name || '', extras: node.extras || null, color: [0.8, 0.8, 0.8], tris: null, lines: null };
    for (const prim of json.meshes[node.mesh].primitives) {
      const mode = prim.mode ?? 4;
      if (mode === 4 && !strip.tris) {
        strip.tris = gather(prim, t);
        const f = json.materials?.[prim.material]?.pbrMetallicRoughness?.baseColorFactor;
        if (f) strip.color = f.slice(0, 3);
      } else if (mode === 1 && !strip.lines) {
        strip.lines = gather(prim, t);
      }
    }
    if (strip.tris) strips.push(strip);
  }
  return strips;
}

/* ---------- small vector and matrix helpers (column-major 4×4, as WebGL wants) ---------- */

const V = {
  sub: (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]],
  add: (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]],
  scale: (a, s) => [a[0] * s, a[1] * s, a[2] * s],
  cross: (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]],
  len: (a) => Math.hypot(a[0], a[1], a[2]),
  norm: (a) => { const l = Math.hypot(a[0], a[1], a[2]) || 1; return [a[0] / l, a[1] / l, a[2] / l]; },
};

function perspective(fovy, aspect, near, far) {
  const f = 1 / Math.tan(fovy / 2), nf = 1 / (near - far);
  return [f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) * nf, -1, 0, 0, 2 * far * near * nf, 0];
}

function lookAt(eye, target, up) {
  const z = V.norm(V.sub(eye, target)), x = V.norm(V.cross(up, z)), y = V.cross(z, x);
  return [x[0], y[0], z[0], 0, x[1], y[1], z[1], 0, x[2], y[2], z[2], 0,
    -(x[0] * eye[0] + x[1] * eye[1] + x[2] * eye[2]),
    -(y[0] * eye[0] + y[1] * eye[1] + y[2] * eye[2]),
    -(z[0] * eye[0] + z[1] * eye[1] + z[2] * eye[2]), 1];
}

function multiply(a, b) {
  const out = new Array(16);
  for (let c = 0; c < 4; c++) {
    for (let r = 0; r < 4; r++) {
      out[c * 4 + r] = a[r] * b[c * 4] + a[4 + r] * b[c * 4 + 1] + a[8 + r] * b[c * 4 + 2] + a[12 + r] * b[c * 4 + 3];
    }
  }
  return out;
}

/* ---------- shaders ---------- */

const VERTEX_SHADER = `
attribute vec3 aPos;
attribute vec3 aNormal;
uniform mat4 uViewProj;
uniform vec3 uOffset;
varying vec3 vNormal;
void main() {
  vNormal = aNormal;
  gl_Position = uViewProj * vec4(aPos + uOffset, 1.0);
}`;

const FRAGMENT_SHADER = `
precision mediump float;
uniform vec4 uColor;
uniform float uLit;   // 1: diffuse + ambient, 0: flat colour (lines)
uniform vec3 uLight;
varying vec3 vNormal;
void main() {
  float d = abs(dot(normalize(vNormal), uLight));   // abs: both sides lit alike
  vec3 c = uColor.rgb * (0.38 + 0.62 * d) + vec3(0.08 * d);   // the lift shows black card's form
  gl_FragColor = vec4(mix(uColor.rgb, c, uLit), uColor.a);
}`;

const HIGHLIGHT = [1.0, 0.42, 0.05];   // the current step's strips
const FOLD_COLOR = [0.13, 0.14, 0.17];
const FOVY = 0.6;   // vertical field of view, radians

/* ---------- the viewer ---------- */

class ShellViewer {
  /** Throws if WebGL is unavailable (the caller shows a message instead). */
  constructor(canvas) {
    this.canvas = canvas;
    const opts = { preserveDrawingBuffer: true, antialias: true };
    const gl = canvas.getContext('webgl', opts) || canvas.getContext('experimental-webgl', opts);
    if (!gl) throw new Error('WebGL is not available in this browser');
    this.gl = gl;
    this.program = this._program();
    this.strips = [];          // {meta, count, tris, lines, lineCount, color, centroid, model}
    this.models = [];          // {name, centre, size, shift}
    this.states = [];          // per strip: 'normal' | 'highlight' | 'hidden'
    this.layers = { A: true, B: true };
    this.explode = 0;          // fraction of the model's size
    this.upAxis = 'z';         // the mesh axis drawn upwards
    this.camera = null;        // {yaw, pitch, dist, pan}: dist and pan in units of the scene radius
    this.scene = { centre: [0, 0, 0], radius: 1 };
    this.drawnTriangles = 0;
    this._pending = false;
    this._controls();
    new ResizeObserver(() => this.render()).observe(canvas);
  }

  _program() {
    const gl = this.gl;
    const shader = (type, src) => {
      const s = gl.createShader(type);
      gl.shaderSource(s, src);
      gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
      return s;
    };
    const p = gl.createProgram();
    gl.attachShader(p, shader(gl.VERTEX_SHADER, VERTEX_SHADER));
    gl.attachShader(p, shader(gl.FRAGMENT_SHADER, FRAGMENT_SHADER));
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(p));
    const u = (n) => gl.getUniformLocation(p, n);
    return {
      p, aPos: gl.getAttribLocation(p, 'aPos'), aNormal: gl.getAttribLocation(p, 'aNormal'),
      uViewProj: u('uViewProj'), uOffset: u('uOffset'), uColor: u('uColor'), uLit: u('uLit'), uLight: u('uLight'),
    };
  }

  /** Replaces the model with a new preview.glb. `fallback[i]` = {model, layer, strip} for node
      i, used when the node has no `extras` (from layout.json's order). Keeps the camera. */
  load(buffer, fallback = []) {
    const gl = this.gl;
    const parsed = parseGlb(buffer);
    for (const s of this.strips) { gl.deleteBuffer(s.triBuf); if (s.lineBuf) gl.deleteBuffer(s.lineBuf); }
    this.strips = parsed.map((p, i) => {
      const meta = { name: p.name, ...(fallback[i] || {}), ...(p.extras || {}) };
      // flat normals: one per triangle, interleaved after each position
      const n = p.tris.length / 9, data = new Float32Array(n * 18), c = [0, 0, 0];
      for (let t = 0; t < n; t++) {
        const a = p.tris.subarray(t * 9, t * 9 + 3), b = p.tris.subarray(t * 9 + 3, t * 9 + 6), d = p.tris.subarray(t * 9 + 6, t * 9 + 9);
        const nm = V.norm(V.cross(V.sub(b, a), V.sub(d, a)));
        for (let k = 0; k < 3; k++) {
          data.set(p.tris.subarray(t * 9 + k * 3, t * 9 + k * 3 + 3), t * 18 + k * 6);
          data.set(nm, t * 18 + k * 6 + 3);
          c[0] += p.tris[t * 9 + k * 3]; c[1] += p.tris[t * 9 + k * 3 + 1]; c[2] += p.tris[t * 9 + k * 3 + 2];
        }
      }
      const triBuf = gl.createBuffer();
      gl.bindBuffer(gl.ARRAY_BUFFER, triBuf);
      gl.bufferData(gl.ARRAY_BUFFER, data, gl.STATIC_DRAW);
      let lineBuf = null;
      if (p.lines && p.lines.length) {
        lineBuf = gl.createBuffer();
        gl.bindBuffer(gl.ARRAY_BUFFER, lineBuf);
        gl.bufferData(gl.ARRAY_BUFFER, p.lines, gl.STATIC_DRAW);
      }
      return {
        meta, count: n, triBuf, lineBuf, lineCount: p.lines ? p.lines.length / 3 : 0,
        color: p.color, centroid: V.scale(c, 1 / (3 * n || 1)), bounds: bounds(p.tris),
      };
    });
    this._arrange();
    this.states = this.strips.map(() => 'normal');
    if (!this.camera) this.resetCamera();
    this.render();
  }

  /** Every model's centre and size, and a shift that puts several models side by side along x
      (each model's glb coordinates are its own, so they would overlap at the origin). */
  _arrange() {
    const byName = new Map();
    for (const s of this.strips) {
      const name = s.meta.model ?? '';
      if (!byName.has(name)) byName.set(name, { name, min: [Infinity, Infinity, Infinity], max: [-Infinity, -Infinity, -Infinity] });
      const m = byName.get(name);
      for (let k = 0; k < 3; k++) { m.min[k] = Math.min(m.min[k], s.bounds.min[k]); m.max[k] = Math.max(m.max[k], s.bounds.max[k]); }
      s.model = m;
    }
    this.models = [...byName.values()];
    const gap = 0.15 * Math.max(...this.models.map((m) => V.len(V.sub(m.max, m.min))), 0);
    let x = 0;
    for (const m of this.models) {
      m.centre = V.scale(V.add(m.min, m.max), 0.5);
      m.size = V.len(V.sub(m.max, m.min)) || 1;
      const w = m.max[0] - m.min[0];
      m.shift = [x + w / 2 - m.centre[0], -m.centre[1], -m.centre[2]];   // models on the x axis
      x += w + gap;
    }
    // the scene: a sphere around every model in its place
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (const m of this.models) {
      for (let k = 0; k < 3; k++) { lo[k] = Math.min(lo[k], m.min[k] + m.shift[k]); hi[k] = Math.max(hi[k], m.max[k] + m.shift[k]); }
    }
    this.scene = this.models.length
      ? { centre: V.scale(V.add(lo, hi), 0.5), radius: V.len(V.sub(hi, lo)) / 2 || 1 }
      : { centre: [0, 0, 0], radius: 1 };
  }

  /** A three-quarter view from above, far enough for the scene's sphere to fit the view. */
  resetCamera() {
    const aspect = (this.canvas.clientWidth || 1) / (this.canvas.clientHeight || 1);
    const half = Math.min(FOVY / 2, Math.atan(Math.tan(FOVY / 2) * aspect));
    this.camera = { yaw: -Math.PI / 3, pitch: 0.5, dist: 1.05 / Math.sin(half), pan: [0, 0, 0] };
    this.render();
  }

  /** states[i] for strip i: 'normal', 'highlight' or 'hidden'. */
  setStates(states) { this.states = states; this.render(); }
  setLayer(layer, on) { this.layers[layer] = on; this.render(); }
  setExplode(fraction) { this.explode = fraction; this.render(); }
  /** Which mesh axis points up: 'z' (most CAD, the examples) or 'y' (glTF, Blender's OBJ). */
  setUp(axis) { this.upAxis = axis === 'y' ? 'y' : 'z'; this.render(); }

  /** The up axis and two horizontal axes after it (right-handed). */
  _basis() {
    return this.upAxis === 'y'
      ? { e1: [1, 0, 0], e2: [0, 0, -1], up: [0, 1, 0] }
      : { e1: [1, 0, 0], e2: [0, 1, 0], up: [0, 0, 1] };
  }

  /** The strip's offset: its model's shift plus, exploded, a move away from the model's centre
      along (strip centroid − model centre), by `explode` times the model's size. */
  _offset(s) {
    const m = s.model, dir = V.sub(s.centroid, m.centre), l = V.len(dir);
    const out = l > 1e-3 * m.size ? V.scale(dir, (this.explode * m.size) / l) : [0, 0, 0];
    return V.add(out, m.shift);
  }

  _eye() {
    const c = this.camera, r = this.scene.radius;
    const target = V.add(this.scene.centre, V.scale(c.pan, r));
    const { e1, e2, up } = this._basis();
    const dir = V.add(V.scale(e1, Math.cos(c.pitch) * Math.cos(c.yaw)),
      V.add(V.scale(e2, Math.cos(c.pitch) * Math.sin(c.yaw)), V.scale(up, Math.sin(c.pitch))));
    return { target, dir, eye: V.add(target, V.scale(dir, c.dist * r)) };
  }

  /** Draws now (the test hooks read drawnTriangles and the pixels right after a change). */
  render() {
    const gl = this.gl, pr = this.program, canvas = this.canvas;
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(canvas.clientWidth * dpr)), h = Math.max(1, Math.round(canvas.clientHeight * dpr));
    if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
    gl.viewport(0, 0, w, h);
    gl.clearColor(0.925, 0.93, 0.94, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    this.drawnTriangles = 0;
    if (!this.strips.length || !this.camera) return;

    const { eye, target, dir } = this._eye(), r = this.scene.radius, c = this.camera;
    const near = Math.max(r * 0.01, (c.dist - 1.5) * r), far = (c.dist + 2 + this.explode * 4) * r;
    const vertical = this._basis().up;
    const viewProj = multiply(perspective(FOVY, w / h, near, far), lookAt(eye, target, vertical));
    // a headlight, a little above and to the left of the eye
    const right = V.norm(V.cross(vertical, dir)), up = V.cross(dir, right);
    const light = V.norm(V.add(dir, V.add(V.scale(up, 0.45), V.scale(right, -0.3))));

    gl.useProgram(pr.p);
    gl.uniformMatrix4fv(pr.uViewProj, false, viewProj);
    gl.uniform3fv(pr.uLight, light);
    gl.enable(gl.DEPTH_TEST);
    gl.disable(gl.CULL_FACE);   // both sides drawn
    gl.enableVertexAttribArray(pr.aPos);

    const shown = [];
    this.strips.forEach((s, i) => {
      const st = this.states[i] || 'normal';
      if (st === 'highlight' || (st === 'normal' && this.layers[s.meta.layer] !== false)) shown.push([s, st]);
    });

    // faces, pushed back a little so the fold lines on them win the depth test
    gl.enable(gl.POLYGON_OFFSET_FILL);
    gl.polygonOffset(1, 2);
    gl.enableVertexAttribArray(pr.aNormal);
    gl.uniform1f(pr.uLit, 1);
    for (const [s, st] of shown) {
      this._faces(s, st === 'highlight' ? [...HIGHLIGHT, 1] : [...s.color, 1]);
      this.drawnTriangles += s.count;
    }
    gl.disable(gl.POLYGON_OFFSET_FILL);

    // fold lines
    gl.disableVertexAttribArray(pr.aNormal);
    gl.vertexAttrib3f(pr.aNormal, 0, 0, 1);
    gl.uniform1f(pr.uLit, 0);
    gl.uniform4fv(pr.uColor, [...FOLD_COLOR, 1]);
    for (const [s] of shown) {
      if (!s.lineBuf) continue;
      gl.uniform3fv(pr.uOffset, this._offset(s));
      gl.bindBuffer(gl.ARRAY_BUFFER, s.lineBuf);
      gl.vertexAttribPointer(pr.aPos, 3, gl.FLOAT, false, 12, 0);
      gl.drawArrays(gl.LINES, 0, s.lineCount);
    }

    // the highlighted strips once more where something hides them (a B strip under layer A):
    // translucent, only where they fail the depth test
    const lit = shown.filter(([, st]) => st === 'highlight');
    if (lit.length) {
      gl.enableVertexAttribArray(pr.aNormal);
      gl.uniform1f(pr.uLit, 1);
      gl.enable(gl.BLEND);
      gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
      gl.depthMask(false);
      gl.depthFunc(gl.GREATER);
      for (const [s] of lit) this._faces(s, [...HIGHLIGHT, 0.45]);
      gl.depthFunc(gl.LESS);
      gl.depthMask(true);
      gl.disable(gl.BLEND);
    }
  }

  _faces(s, color) {
    const gl = this.gl, pr = this.program;
    gl.uniform3fv(pr.uOffset, this._offset(s));
    gl.uniform4fv(pr.uColor, color);
    gl.bindBuffer(gl.ARRAY_BUFFER, s.triBuf);
    gl.vertexAttribPointer(pr.aPos, 3, gl.FLOAT, false, 24, 0);
    gl.vertexAttribPointer(pr.aNormal, 3, gl.FLOAT, false, 24, 12);
    gl.drawArrays(gl.TRIANGLES, 0, s.count * 3);
  }

  /** Draws at the next animation frame (for drags, many events a frame). */
  _later() {
    if (this._pending) return;
    this._pending = true;
    requestAnimationFrame(() => { this._pending = false; this.render(); });
  }

  /* Left drag orbits, right drag or shift-drag pans, the wheel zooms, double-click resets. */
  _controls() {
    const cv = this.canvas;
    let drag = null;
    cv.addEventListener('contextmenu', (e) => e.preventDefault());
    cv.addEventListener('pointerdown', (e) => {
      if (!this.camera) return;
      drag = { x: e.clientX, y: e.clientY, pan: e.button === 2 || e.shiftKey };
      cv.setPointerCapture(e.pointerId);
    });
    cv.addEventListener('pointermove', (e) => {
      if (!drag) return;
      const dx = e.clientX - drag.x, dy = e.clientY - drag.y, c = this.camera;
      drag.x = e.clientX; drag.y = e.clientY;
      if (drag.pan) {
        const { dir } = this._eye();
        const right = V.norm(V.cross(this._basis().up, dir)), up = V.cross(dir, right);
        const k = (2 * Math.tan(FOVY / 2) * c.dist) / cv.clientHeight;   // scene radii per pixel at the target
        c.pan = V.add(c.pan, V.add(V.scale(right, -dx * k), V.scale(up, dy * k)));
      } else {
        c.yaw -= dx * 0.008;
        c.pitch = Math.max(-1.55, Math.min(1.55, c.pitch + dy * 0.008));
      }
      this._later();
    });
    const end = () => { drag = null; };
    cv.addEventListener('pointerup', end);
    cv.addEventListener('pointercancel', end);
    cv.addEventListener('wheel', (e) => {
      if (!this.camera) return;
      e.preventDefault();
      const c = this.camera;
      c.dist = Math.max(0.3, Math.min(30, c.dist * Math.exp(e.deltaY * 0.0012)));
      this._later();
    }, { passive: false });
    cv.addEventListener('dblclick', () => this.resetCamera());
  }
}

function bounds(flat) {
  const min = [Infinity, Infinity, Infinity], max = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < flat.length; i += 3) {
    for (let k = 0; k < 3; k++) { min[k] = Math.min(min[k], flat[i + k]); max[k] = Math.max(max[k], flat[i + k]); }
  }
  return { min, max };
}

window.ShellViewer = ShellViewer;
