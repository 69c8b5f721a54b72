/* app.js: the live page of `twofold watch --serve`. Follows the builds through /api/events,
   loads the last good build's outputs (report.json, layout.json, the sheets' SVGs,
   preview.glb) from /out/, and renders the sheets, the 3D shell (viewer.js), the assembly
   steps and the figures in place, keeping zoom, pan, camera, toggles and the chosen step.
   Test hooks: window.twofold. */
'use strict';

const $ = (id) => document.getElementById(id);
const SVG_NS = 'http://www.w3.org/2000/svg';

const esc = (s) => String(s ?? '').replace(/[&<>"']/g, (c) => `&#${c.charCodeAt(0)};`);
const pct = (x) => (typeof x === 'number' ? `${Math.round(x * 100)} %` : '–');
const num = (x, digits = 2) => (typeof x === 'number' ? x.toFixed(digits) : '–');
const fmt = (x) => (typeof x === 'number' ? String(x) : '–');

/* ---------- what is on screen ---------- */

const page = {
  latest: null,      // the last state received
  loaded: -1,        // the generation whose outputs are on screen, -1 before any
  loadToken: 0,      // bumped at every load; an older load that finishes is dropped
  inFlight: false,
  inFlightGen: -1,   // the generation being loaded
  report: null,
  layout: null,
  steps: [],         // every model's steps in one list: {model, strips:[{layer, strip, tag}], onto}
  step: 0,           // the chosen step, 1-based; 0 shows everything
  viewer: null,
  views: new Map(),  // sheet id → {x, y, w, h, W, H}: the viewBox of a zoomed sheet
};

// Test hooks (a browser test reads them; keep the names)
window.twofold = {
  generation: -1,
  ready: false,
  status: 'ok',
  steps: 0,
  selectStep: (k) => selectStep(Number(k) || 0, { scroll: true }),
  get drawnTriangles() { return page.viewer ? page.viewer.drawnTriangles : 0; },
};

/* ---------- following the builds ---------- */

function onState(s) {
  const prev = page.latest;
  if (prev && s.generation < prev.generation) return;   // an /api/state answer older than an event
  page.latest = s;
  window.twofold.status = s.status;

  $('summary').textContent = s.summary || '';
  $('building').hidden = !s.building;
  const failed = s.status === 'failed';
  document.body.classList.toggle('failed', failed);
  $('error').hidden = !failed;
  if (failed) {
    $('error-text').textContent = s.error || 'The build failed.';
    $('error-note').textContent = s.outputs?.length
      ? 'Below is the last good build, as it was.'
      : 'Nothing has been built yet.';
  }

  const outputs = s.outputs || [];
  // The outputs served are the last good build's (a failed build keeps them): load them when
  // they are not the ones on screen.
  const want = outputs.length > 0 && s.outputs_generation !== page.loaded;
  if (want && !(page.inFlight && page.inFlightGen === s.outputs_generation)) load(s);
  settle();
}

/** The hooks say "rendered" once nothing is loading: generation is the latest state's. */
function settle() {
  if (page.inFlight || !page.latest) return;
  window.twofold.generation = page.latest.generation;
  window.twofold.ready = true;
  $('waiting').hidden = true;
}

async function load(s) {
  const token = ++page.loadToken;
  page.inFlight = true;
  const gen = s.outputs_generation;
  page.inFlightGen = gen;
  window.twofold.ready = false;
  const url = (path) => `/out/${path.split('/').map(encodeURIComponent).join('/')}?g=${gen}`;
  const get = async (path, as) => {
    // A file that does not come within 20 s is asked for again (the catch below).
    const r = await fetch(url(path), { cache: 'no-store', signal: AbortSignal.timeout(20000) });
    if (!r.ok) throw new Error(`${path}: HTTP ${r.status}`);
    return r[as]();
  };
  try {
    const [report, layout] = await Promise.all([get('report.json', 'json'), get('layout.json', 'json')]);
    const svgs = await Promise.all(layout.sheets.map((sh) => get(sh.svg, 'text')));
    const glb = s.outputs.includes('preview.glb') ? await get('preview.glb', 'arrayBuffer') : null;
    if (token !== page.loadToken) return;   // a newer build came in meanwhile
    render(report, layout, svgs, glb);
    page.loaded = gen;
    $('load-error').hidden = true;
  } catch (e) {
    if (token !== page.loadToken) return;
    // Files can change under us while the next build writes them: say so, try again shortly.
    $('load-error').hidden = false;
    $('load-error').textContent = `Could not load the build's files (${e.message}); trying again…`;
    setTimeout(() => {
      const now = page.latest;
      if (!page.inFlight && now.outputs_generation === gen && page.loaded !== gen) load(now);
    }, 1500);
    return;
  } finally {
    if (token === page.loadToken) page.inFlight = false;
  }
  settle();
}

function render(report, layout, svgs, glb) {
  page.report = report;
  page.layout = layout;
  $('content').hidden = false;
  const name = report.project || 'twofold';
  $('project').textContent = name;
  document.title = `${name} · twofold`;
  renderSheets(layout, svgs);
  renderShell(layout, glb);
  renderFigures(report);
  renderSteps(report);
}

/* ---------- sheets ---------- */

function renderSheets(layout, svgs) {
  const box = $('sheets');
  const old = new Map([...box.querySelectorAll('.sheet')].map((el) => [el.dataset.sheet, el]));
  const parser = new DOMParser();
  layout.sheets.forEach((sh, i) => {
    let el = old.get(sh.id);
    old.delete(sh.id);
    if (!el) el = newSheet();
    box.appendChild(el);   // in layout order
    Object.assign(el.dataset, { sheet: sh.id, layer: sh.layer, width: sh.width, height: sh.height });
    const view = el.querySelector('.sheet-view');
    view.style.aspectRatio = `${sh.width} / ${sh.height}`;

    const text = svgs[i].replace(/^\s*<\?xml[^>]*\?>/, '');
    const svg = document.importNode(parser.parseFromString(text, 'image/svg+xml').documentElement, true);
    svg.removeAttribute('width');
    svg.removeAttribute('height');
    // the paper and its margin, under the lines
    const paper = svgEl('g', { class: 'paper' });
    paper.append(svgEl('rect', { x: 0, y: 0, width: sh.width, height: sh.height, class: 'sheet-paper' }));
    if (sh.margin > 0) {
      paper.append(svgEl('rect', { x: sh.margin, y: sh.margin, width: sh.width - 2 * sh.margin, height: sh.height - 2 * sh.margin, class: 'sheet-margin' }));
    }
    svg.insertBefore(paper, svg.firstChild);
    view.replaceChildren(svg);
    applyView(el);

    const use = page.report?.build?.nesting?.sheets?.find((n) => n.id === sh.id);
    const density = use?.printable_density;
    el.querySelector('figcaption').innerHTML =
      `<b>${esc(sh.id)}</b><span>layer ${esc(sh.layer)}</span>` +
      `<span><i class="swatch" style="background:${esc(sh.material?.color || '#fff')}"></i>${esc(sh.material?.name || '')}</span>` +
      `<span>${pct(density)} density</span><span>${sh.pieces.length} pieces</span>` +
      `<span>${+sh.width} × ${+sh.height} mm</span>`;
  });
  for (const el of old.values()) el.remove();
}

function svgEl(tag, attrs) {
  const el = document.createElementNS(SVG_NS, tag);
  for (const [k, v] of Object.entries(attrs)) el.setAttribute(k, v);
  return el;
}

/** A sheet's frame, with wheel zoom, drag pan, double-click reset, click to pick a strip. */
function newSheet() {
  const el = document.createElement('figure');
  el.className = 'sheet';
  el.innerHTML = '<div class="sheet-view"></div><figcaption></figcaption>';
  const view = el.firstChild;
  const full = () => ({ x: 0, y: 0, w: +el.dataset.width, h: +el.dataset.height });
  const current = () => page.views.get(el.dataset.sheet) || full();
  // the point of the sheet (mm) under the pointer
  const at = (e) => {
    const svg = view.querySelector('svg');
    const p = new DOMPoint(e.clientX, e.clientY).matrixTransform(svg.getScreenCTM().inverse());
    return [p.x, p.y];
  };
  const set = (v) => {
    page.views.set(el.dataset.sheet, { ...v, W: +el.dataset.width, H: +el.dataset.height });
    applyView(el);
  };

  view.addEventListener('wheel', (e) => {
    e.preventDefault();
    const v = current(), f = full(), [px, py] = at(e);
    const k = Math.min(Math.max(Math.exp(e.deltaY * 0.0015), f.w / 50 / v.w), (f.w * 1.5) / v.w);
    set({ x: px - (px - v.x) * k, y: py - (py - v.y) * k, w: v.w * k, h: v.h * k });
  }, { passive: false });

  let drag = null;
  view.addEventListener('pointerdown', (e) => {
    if (e.button !== 0) return;
    drag = { start: at(e), moved: 0, x: e.clientX, y: e.clientY };
    view.setPointerCapture(e.pointerId);
  });
  view.addEventListener('pointermove', (e) => {
    if (!drag) return;
    drag.moved = Math.max(drag.moved, Math.hypot(e.clientX - drag.x, e.clientY - drag.y));
    if (drag.moved < 3) return;
    // keep the sheet point grabbed under the pointer
    const v = current(), [px, py] = at(e);
    set({ ...v, x: v.x + drag.start[0] - px, y: v.y + drag.start[1] - py });
    view.classList.add('panning');
  });
  view.addEventListener('pointerup', (e) => {
    if (drag && drag.moved < 3) pickOnSheet(el.dataset.sheet, at(e));
    drag = null;
    view.classList.remove('panning');
  });
  view.addEventListener('dblclick', () => { page.views.delete(el.dataset.sheet); applyView(el); });
  return el;
}

/** Puts the sheet's kept zoom and pan on its SVG (dropped if the sheet changed size). */
function applyView(el) {
  const svg = el.querySelector('svg');
  if (!svg) return;
  const W = +el.dataset.width, H = +el.dataset.height, v = page.views.get(el.dataset.sheet);
  if (v && (v.W !== W || v.H !== H)) page.views.delete(el.dataset.sheet);
  const u = page.views.get(el.dataset.sheet) || { x: 0, y: 0, w: W, h: H };
  svg.setAttribute('viewBox', `${u.x} ${u.y} ${u.w} ${u.h}`);
  el.classList.toggle('zoomed', page.views.has(el.dataset.sheet));
}

/** A click on a sheet: the step of the strip under it, if any. */
function pickOnSheet(sheetId, [x, y]) {
  const sheet = page.layout?.sheets.find((s) => s.id === sheetId);
  const piece = sheet?.pieces.find((p) => p.placed.some((f) => inside(f.points, x, y)));
  if (!piece) return;
  const k = page.steps.findIndex((st) => st.model === piece.model && st.strips.some((s) => s.strip === piece.strip));
  if (k >= 0) selectStep(k + 1, { scroll: false });
}

function inside(points, x, y) {
  let hit = false;
  for (let i = 0, j = points.length - 1; i < points.length; j = i++) {
    const [xi, yi] = points[i], [xj, yj] = points[j];
    if ((yi > y) !== (yj > y) && x < ((xj - xi) * (y - yi)) / (yj - yi) + xi) hit = !hit;
  }
  return hit;
}

/** The sheet holding a model's strip, and the piece on it. */
function findPiece(model, strip) {
  for (const sheet of page.layout?.sheets || []) {
    const piece = sheet.pieces.find((p) => p.model === model && p.strip === strip);
    if (piece) return { sheet, piece };
  }
  return null;
}

/** One overlay per sheet with the chosen step's strips: a polygon per placed face. */
function drawOverlays(step) {
  document.querySelectorAll('#sheets .overlay').forEach((g) => g.remove());
  if (!step) return;
  for (const s of step.strips) {
    const found = findPiece(step.model, s.strip);
    const svg = found && document.querySelector(`#sheets .sheet[data-sheet="${CSS.escape(found.sheet.id)}"] svg`);
    if (!svg) continue;
    const g = svgEl('g', { class: 'overlay' });
    for (const f of found.piece.placed) {
      g.append(svgEl('polygon', { class: 'highlight', points: f.points.map((p) => p.join(',')).join(' ') }));
    }
    svg.append(g);
  }
}

/* ---------- 3D shell ---------- */

function initViewer() {
  try {
    page.viewer = new ShellViewer($('shell'));
  } catch (e) {
    $('shell').hidden = true;
    const note = $('shell-note');
    note.hidden = false;
    note.textContent = `No 3D view: ${e.message}.`;
    return;
  }
  $('layer-a').addEventListener('change', (e) => page.viewer.setLayer('A', e.target.checked));
  $('layer-b').addEventListener('change', (e) => page.viewer.setLayer('B', e.target.checked));
  $('explode').addEventListener('input', (e) => page.viewer.setExplode(e.target.value / 100));
  $('reset-view').addEventListener('click', () => page.viewer.resetCamera());
  page.viewer.setLayer('A', $('layer-a').checked);
  page.viewer.setLayer('B', $('layer-b').checked);
  page.viewer.setExplode($('explode').value / 100);
  // The up axis is the mesh's convention, not the build's: remembered across visits.
  const up = $('up-axis');
  up.value = localStorage.getItem('twofold.up') === 'y' ? 'y' : 'z';
  page.viewer.setUp(up.value);
  up.addEventListener('change', () => {
    localStorage.setItem('twofold.up', up.value);
    page.viewer.setUp(up.value);
  });
}

function renderShell(layout, glb) {
  const v = page.viewer;
  if (!v) return;
  const note = $('shell-note');
  if (!glb) {
    note.hidden = false;
    note.innerHTML = 'This build wrote no <code>preview.glb</code>: add <code>"glb"</code> to ' +
      '<code>formats</code> under <code>[output]</code> in the manifest to see the shell in 3D.';
    $('shell').hidden = true;
    return;
  }
  // the nodes' order, for a preview without extras: per model, layer A's strips then B's
  const order = [];
  for (const m of layout.models) {
    for (const layer of ['A', 'B']) {
      for (const s of m.layers[layer]?.strips || []) order.push({ model: m.name, layer, strip: s.id });
    }
  }
  $('shell').hidden = false;
  note.hidden = true;
  try {
    v.load(glb, order);
  } catch (e) {
    note.hidden = false;
    note.textContent = `Could not read preview.glb: ${e.message}`;
  }
}

/** The viewer's strip states for the chosen step: earlier steps as they are, the step's own
    strips highlighted, later ones hidden; everything when no step is chosen. */
function updateShell() {
  const v = page.viewer;
  if (!v || !v.strips.length) return;
  const key = (model, strip) => `${model}\u0000${strip}`;
  const when = new Map();
  page.steps.forEach((st, i) => st.strips.forEach((s) => when.set(key(st.model, s.strip), i + 1)));
  const k = page.step;
  v.setStates(v.strips.map((s) => {
    if (!k) return 'normal';
    const at = when.get(key(s.meta.model, s.meta.strip));
    if (at === k) return 'highlight';
    return at !== undefined && at < k ? 'normal' : 'hidden';
  }));
}

/* ---------- assembly ---------- */

function renderSteps(report) {
  const before = page.steps[page.step - 1];
  page.steps = [];
  const list = $('step-list');
  list.replaceChildren();
  const orders = new Set();
  for (const m of report.models || []) {
    const steps = m.assembly?.steps || [];
    if (m.assembly?.order) orders.add(m.assembly.order);
    if (!steps.length) continue;
    const head = document.createElement('li');
    head.className = 'model';
    head.textContent = `${m.name}: steps ${page.steps.length + 1}–${page.steps.length + steps.length}`;
    list.append(head);
    for (const st of steps) {
      page.steps.push({ model: m.name, strips: st.strips || [], onto: st.onto || [] });
      const n = page.steps.length;
      const li = document.createElement('li');
      li.innerHTML = `<button type="button" data-step="${n}"><span class="n">${n}</span>${esc(stepName(page.steps[n - 1]))}</button>`;
      list.append(li);
    }
  }
  const n = page.steps.length;
  window.twofold.steps = n;
  const slider = $('step');
  slider.max = Math.max(1, n);
  slider.disabled = n === 0;
  $('step-count').textContent = n ? `${n} steps, ${[...orders].join(' / ')} order; numbered across all models` : '';
  $('assembly-empty').hidden = n > 0;

  // the chosen step again: the same strips if they are still a step, or else the same number
  let k = 0;
  if (before) {
    const same = page.steps.findIndex((st) => st.model === before.model &&
      st.strips.map((s) => s.strip).join() === before.strips.map((s) => s.strip).join());
    k = same >= 0 ? same + 1 : page.step <= n ? page.step : 0;
  }
  selectStep(k, { scroll: false });
}

const stepName = (st) => st.strips.map((s) => s.tag || s.strip).join(' + ');

function selectStep(k, { scroll }) {
  const n = page.steps.length;
  k = Number.isInteger(k) && k >= 1 && k <= n ? k : 0;
  page.step = k;
  const slider = $('step');
  if (k) slider.value = k;
  slider.classList.toggle('idle', !k);
  $('show-all').disabled = !k;
  $('prev').disabled = n === 0 || k === 1;
  $('next').disabled = n === 0 || k === n;

  const step = page.steps[k - 1];
  const info = $('step-info');
  if (!step) {
    info.textContent = n ? `All ${n} steps shown. Move the slider, or click a strip on a sheet, to follow the assembly.` : '';
  } else {
    const parts = step.strips.map((s) => {
      const found = findPiece(step.model, s.strip);
      return `${s.tag || s.strip}${found ? ` (sheet ${found.sheet.id})` : ''}`;
    });
    const onto = step.onto.length ? `, glue onto ${step.onto.join(', ')}` : ', the first piece of its part';
    info.textContent = `Step ${k} of ${n}: ${parts.join(' + ')}${onto}`;
  }
  document.querySelectorAll('#step-list button').forEach((b) => b.classList.toggle('current', +b.dataset.step === k));
  document.querySelectorAll('#sheets .sheet').forEach((el) => el.classList.remove('current'));

  drawOverlays(step);
  updateShell();
  if (step) {
    const found = findPiece(step.model, step.strips[0].strip);
    const el = found && document.querySelector(`#sheets .sheet[data-sheet="${CSS.escape(found.sheet.id)}"]`);
    if (el) {
      el.classList.add('current');
      if (scroll) el.scrollIntoView({ block: 'nearest', behavior: 'smooth' });
    }
    if (scroll) document.querySelector(`#step-list button[data-step="${k}"]`)?.scrollIntoView({ block: 'nearest' });
  }
}

function initAssembly() {
  $('step').addEventListener('input', (e) => selectStep(+e.target.value, { scroll: true }));
  $('prev').addEventListener('click', () => selectStep(page.step ? Math.max(1, page.step - 1) : page.steps.length, { scroll: true }));
  $('next').addEventListener('click', () => selectStep(page.step + 1, { scroll: true }));
  $('show-all').addEventListener('click', () => selectStep(0, { scroll: false }));
  $('step-list').addEventListener('click', (e) => {
    const b = e.target.closest('button[data-step]');
    if (b) selectStep(+b.dataset.step, { scroll: true });
  });
  // ← → step through, Esc shows all (unless a field or slider has the focus: it takes the keys)
  document.addEventListener('keydown', (e) => {
    if (e.target.closest('input, textarea, select') || e.altKey || e.ctrlKey || e.metaKey) return;
    if (e.key === 'ArrowRight' || e.key === 'ArrowLeft') {
      e.preventDefault();
      $(e.key === 'ArrowRight' ? 'next' : 'prev').click();
    } else if (e.key === 'Escape') {
      selectStep(0, { scroll: false });
    }
  });
}

/* ---------- figures ---------- */

function renderFigures(report) {
  const models = report.models || [];
  const rows = models.map((m) => `<tr><th>${esc(m.name)}</th><td>${fmt(m.faces)}</td>` +
    `<td>${fmt(m.strips?.A)} / ${fmt(m.strips?.B)}</td><td>${pct(m.coverage)}</td><td>${fmt(m.unconnected)}</td></tr>`).join('');
  $('fig-models').innerHTML =
    `<thead><tr><th>Model</th><th>faces</th><th>strips A / B</th><th>coverage</th><th>unconnected</th></tr></thead><tbody>${rows}</tbody>`;

  const b = report.build || {}, mu = b.material_use || {};
  const A = mu.A || {}, B = mu.B || {}, T = mu.total || {};
  const row = (label, f, cls = '') => `<tr class="${cls}"><th>${label}</th><td>${f(A)}</td><td>${f(B)}</td><td>${f(T)}</td></tr>`;
  $('fig-build').innerHTML =
    '<thead><tr><th>Material</th><th>layer A</th><th>layer B</th><th>total</th></tr></thead><tbody>' +
    row('sheets', (x) => `<b>${fmt(x.sheets)}</b>`) +
    row('area bound', (x) => fmt(x.area_bound)) +
    row('bound at 60 %', (x) => fmt(x.area_bound_60)) +
    row('density', (x) => pct(x.printable_density)) +
    row('fill median', (x) => num(x.fill_median)) +
    '</tbody>';

  const seconds = b.cutting?.total?.seconds;
  const metres = (mm) => (typeof mm === 'number' ? `${(mm / 1000).toFixed(1)} m` : '–');
  $('fig-cut').innerHTML =
    `<div><dt>cut length</dt><dd>${metres(b.cut_length)}</dd></div>` +
    `<div><dt>fold length</dt><dd>${metres(b.fold_length)}</dd></div>` +
    `<div><dt>cutting time</dt><dd>${typeof seconds === 'number' ? `${Math.round(seconds / 60)} min` : '–'}` +
    `${b.cutting?.profile ? ` <small>(${esc(b.cutting.profile)})</small>` : ''}</dd></div>`;

  const warnings = report.warnings || [];
  $('fig-warnings-head').textContent = warnings.length ? `Warnings (${warnings.length})` : 'No warnings';
  $('fig-warnings').innerHTML = warnings.map((w) => {
    if (typeof w === 'string') {   // as the CLI prints it: the message, then indented help lines
      const [first, ...rest] = w.split('\n');
      return `<li>${esc(first)}${rest.map((l) => `<div class="help">${esc(l.trim())}</div>`).join('')}</li>`;
    }
    const where = w.file ? `${w.file}${w.location ? `:${w.location.line}:${w.location.column}` : ''}` : '';
    return `<li>${esc(w.message)}${where ? ` <code>${esc(where)}</code>` : ''}` +
      `${w.help ? `<div class="help">${esc(w.help)}</div>` : ''}</li>`;
  }).join('');
}

/* ---------- start ---------- */

function start() {
  initViewer();
  initAssembly();
  const events = new EventSource('/api/events');   // reconnects by itself after an error
  events.onmessage = (e) => {
    try { onState(JSON.parse(e.data)); } catch (err) { console.error('bad event', err); }
  };
  events.onerror = () => { $('offline').hidden = false; };
  events.onopen = () => { $('offline').hidden = true; };
  // the first state, in case the event stream is slow to open
  fetch('/api/state', { cache: 'no-store' }).then((r) => r.json()).then((s) => { if (!page.latest) onState(s); }).catch(() => {});
}

start();
