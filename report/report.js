// The ilslam report page: draws the runs' data (the JSON in #ilslam-data, written by `ilslam report`) with uPlot
// (time series) and three.js (the 3D map), both inlined from npm. Plain script, no build step: the page must open
// from a file, offline, in any current browser. window.ilslamReport tells tests when the page is drawn.
'use strict';

const ilslam = (window.ilslamReport = { ready: false, plots: [], errors: [], openMs: 0, canvas3d: null, timings: {} });
// Milliseconds since navigation start at each step of drawing the page (docs/report.md quotes them).
const mark = (step) => { ilslam.timings[step] = Math.round(performance.now()); };
const PALETTE = ['#1e88e5', '#e53935', '#43a047', '#fb8c00', '#8e24aa', '#00897b'];
const STAGES = [
  ['extraction_ms', 'extraction', '#1e88e5'], ['tracking_ms', 'tracking', '#43a047'],
  ['mapping_ms', 'mapping (inline)', '#8e24aa'], ['detector_ms', 'detector', '#fb8c00'],
  ['lines_ms', 'lines', '#00acc1'], ['frame_ms', 'whole frame', '#424242'],
];
const STEPS = [
  ['removed_regions', 'dynamic regions', '#e53935'], ['removed_epipolar', 'epipolar check', '#fb8c00'],
  ['removed_reprojection', 'reprojection check', '#8e24aa'],
];

function showError(message) {
  ilslam.errors.push(String(message));
  const box = document.getElementById('error');
  box.hidden = false;
  box.textContent += (box.textContent ? '\n' : '') + 'error: ' + message;
}
window.addEventListener('error', (e) => showError(e.message));
window.addEventListener('unhandledrejection', (e) => showError(e.reason && e.reason.message ? e.reason.message : e.reason));

function element(tag, attributes = {}, text = '') {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attributes)) e.setAttribute(k, v);
  if (text) e.textContent = text;
  return e;
}

const fixed = (v, digits) => (v === undefined || v === null || Number.isNaN(v) ? '-' : Number(v).toFixed(digits));

// ---- summary -------------------------------------------------------------------------------------------------
function renderSummary(runs) {
  const rows = [
    ['frames', (s) => s.frames],
    ['tracked', (s) => (s.frames ? fixed((100 * s.frames_tracked) / s.frames, 1) + ' %' : '-')],
    ['lost events / relocalisations', (s) => `${s.lost_events ?? '-'} / ${s.relocalisations ?? '-'}`],
    ['keyframes', (s) => s.keyframes],
    ['map points', (s) => s.map_points],
    ['map lines', (s) => s.lines?.map_lines ?? s.map_lines],
    ['ATE RMSE (mm)', (s) => fixed(s.ate ? s.ate.rmse * 1000 : undefined, 1)],
    ['RPE trans RMSE (mm) / rot (deg)', (s) => (s.rpe ? `${fixed(s.rpe.trans_rmse * 1000, 1)} / ${fixed(s.rpe.rot_rmse, 3)}` : '-')],
    ['lines', (s) => s.lines?.use ?? '-'],
    ['Point-Line frames', (s) => (s.lines ? fixed(100 * s.lines.point_line_share, 1) + ' %' : '-')],
    ['frame time median (ms)', (s) => fixed(s.time_ms?.frame?.median, 1)],
    ['detector', (s) => s.dynamic?.detector ?? '-'],
  ];
  const table = element('table');
  const head = element('tr');
  head.appendChild(element('th', {}, 'run'));
  runs.forEach((r, i) => {
    const th = element('th');
    const sw = element('span', { class: 'swatch', style: `background:${PALETTE[i % PALETTE.length]}` });
    th.appendChild(sw);
    th.appendChild(document.createTextNode(r.name));
    head.appendChild(th);
  });
  table.appendChild(head);
  for (const [label, get] of rows) {
    const tr = element('tr');
    tr.appendChild(element('td', {}, label));
    for (const r of runs) tr.appendChild(element('td', {}, String(get(r.stats) ?? '-')));
    table.appendChild(tr);
  }
  document.getElementById('summary-table').appendChild(table);
}

// ---- time series (uPlot) -------------------------------------------------------------------------------------
// uPlot wants one shared, sorted x array: the union of the series' x values, with null where a series has none.
function joinSeries(series) {
  const xs = [...new Set(series.flatMap((s) => s.x))].sort((a, b) => a - b);
  const index = new Map(xs.map((x, i) => [x, i]));
  const ys = series.map((s) => {
    const y = new Array(xs.length).fill(null);
    s.x.forEach((x, i) => { y[index.get(x)] = s.y[i]; });
    return y;
  });
  return [xs, ...ys];
}

// Lost (red) and relocalised (green) events of every run, as vertical lines over the plot.
function eventsPlugin(events) {
  return {
    hooks: {
      draw: (u) => {
        const { ctx } = u;
        const { top, height } = u.bbox;
        ctx.save();
        ctx.lineWidth = 2 * devicePixelRatio;
        ctx.setLineDash([4 * devicePixelRatio, 3 * devicePixelRatio]);
        for (const e of events) {
          const x = u.valToPos(e.t, 'x', true);
          ctx.strokeStyle = e.kind === 'lost' ? '#d50000' : '#00c853';
          ctx.beginPath();
          ctx.moveTo(x, top);
          ctx.lineTo(x, top + height);
          ctx.stroke();
        }
        ctx.restore();
      },
    },
  };
}

// Point-Line frames as shaded spans, one horizontal band per run.
function modesPlugin(bands) {
  return {
    hooks: {
      drawClear: (u) => {
        const { ctx } = u;
        const { left, top, width, height } = u.bbox;
        const h = height / Math.max(1, bands.length);
        ctx.save();
        bands.forEach((b, k) => {
          ctx.fillStyle = b.color + '2e';
          for (const [t0, t1] of b.spans) {
            const x0 = Math.max(left, u.valToPos(t0, 'x', true)), x1 = Math.min(left + width, u.valToPos(t1, 'x', true));
            if (x1 > x0) ctx.fillRect(x0, top + k * h, Math.max(1, x1 - x0), h);
          }
        });
        ctx.restore();
      },
    },
  };
}

function timePlot(container, title, yLabel, series, plugins = [], extraScale = null) {
  if (!series.length || series.every((s) => !s.x.length)) return null;
  const div = element('div');
  container.appendChild(div);
  const axes = [{ label: 'time (s)' }, { label: yLabel, size: 60 }];
  const scales = { x: { time: false } };
  if (extraScale) {
    axes.push({ label: extraScale.label, scale: extraScale.name, side: 1, grid: { show: false }, size: 60 });
    scales[extraScale.name] = {};
  }
  const opts = {
    title,
    width: Math.max(400, (container.clientWidth || 900) - 10),
    height: 230,
    scales,
    axes,
    series: [{ label: 't' }, ...series.map((s) => ({
      label: s.label, stroke: s.color, width: s.width ?? 1.5, dash: s.dash, spanGaps: true,
      scale: s.scale ?? 'y', points: { show: false },
    }))],
    plugins,
  };
  const plot = new uPlot(opts, joinSeries(series), div);
  ilslam.plots.push(plot);
  return plot;
}

function spansOf(t, modes) {
  const spans = [];
  let start = null;
  for (let i = 0; i < t.length; ++i) {
    const pl = modes[i] === 'point_line';
    if (pl && start === null) start = i;
    if ((!pl || i === t.length - 1) && start !== null) {
      const end = pl ? i : i - 1;
      const half = i > 0 ? (t[Math.min(i, t.length - 1)] - t[Math.max(0, i - 1)]) / 2 : 0.016;
      spans.push([t[start] - half, t[end] + half]);
      start = null;
    }
  }
  return spans;
}

function eventsOf(run, t0) {
  const f = run.frames;
  const events = [];
  if (!f) return events;
  for (let i = 1; i < f.state.length; ++i) {
    if (f.state[i] === 'lost' && f.state[i - 1] === 'ok') events.push({ t: f.timestamp[i] - t0, kind: 'lost' });
    if (f.state[i] === 'ok' && f.state[i - 1] === 'lost') events.push({ t: f.timestamp[i] - t0, kind: 'relocalised' });
  }
  return events;
}

function renderTimeSeries(runs, t0) {
  const colour = (i) => PALETTE[i % PALETTE.length];
  const events = runs.flatMap((r) => eventsOf(r, t0));
  const ev = eventsPlugin(events);
  const many = runs.length > 1;
  const name = (r, what) => (many ? `${r.name} ${what}` : what);
  const shift = (t) => t.map((v) => v - t0);

  timePlot(document.getElementById('plot-ate'), 'ATE over time', 'error (mm)',
    runs.filter((r) => r.ate).map((r) => ({ label: name(r, 'ATE'), color: colour(runs.indexOf(r)), x: shift(r.ate.t), y: r.ate.error.map((e) => e * 1000) })), [ev]);
  timePlot(document.getElementById('plot-rpe'), 'RPE over time (1 s)', 'translation (mm)',
    runs.filter((r) => r.rpe).flatMap((r) => [
      { label: name(r, 'RPE trans'), color: colour(runs.indexOf(r)), x: shift(r.rpe.t), y: r.rpe.translation.map((e) => e * 1000) },
      { label: name(r, 'RPE rot (deg)'), color: colour(runs.indexOf(r)), dash: [5, 4], scale: 'deg', x: shift(r.rpe.t), y: r.rpe.rotation_deg },
    ]), [ev], { name: 'deg', label: 'rotation (deg)' });

  const qSeries = [];
  const bands = [];
  runs.forEach((r, i) => {
    const m = r.modes ?? (r.frames ? { t: r.frames.timestamp, q: r.frames.q, mode: r.frames.mode } : null);
    if (!m) return;
    const t = shift(m.t);
    qSeries.push({ label: name(r, 'Q'), color: colour(i), x: t, y: m.q });
    bands.push({ color: colour(i), spans: spansOf(t, m.mode) });
  });
  const thresholds = [...new Set(runs.map((r) => r.threshold))];
  const allT = qSeries.flatMap((s) => s.x);
  if (allT.length) {
    const lo = Math.min(...allT), hi = Math.max(...allT);
    thresholds.forEach((th) => qSeries.push({ label: `threshold ${th}`, color: '#000000', dash: [6, 4], width: 1, x: [lo, hi], y: [th, th] }));
  }
  timePlot(document.getElementById('plot-q'), 'Q per frame (shaded: Point-Line mode)', 'Q', qSeries, [modesPlugin(bands), ev]);

  for (const r of runs) {
    if (!r.frames) continue;
    const t = shift(r.frames.timestamp);
    timePlot(document.getElementById('plot-time'), name(r, 'time per stage'), 'ms',
      STAGES.filter(([k]) => r.frames[k]).map(([k, label, c]) => ({ label, color: c, x: t, y: r.frames[k] })), [ev]);
    timePlot(document.getElementById('plot-removed'), name(r, 'keypoints removed per step'), 'keypoints',
      STEPS.filter(([k]) => r.frames[k]).map(([k, label, c]) => ({ label, color: c, x: t, y: r.frames[k] })), [ev]);
  }
}

// ---- trajectory views (2D canvas: equal axis scales, which a time-series library does not keep) -------------
function niceStep(range) {
  const raw = range / 6, p = Math.pow(10, Math.floor(Math.log10(raw)));
  return [1, 2, 5, 10].map((m) => m * p).find((s) => s >= raw) ?? raw;
}

function drawTrajectoryView(canvas, paths, a, b) {
  const ctx = canvas.getContext('2d');
  const W = canvas.width, H = canvas.height, pad = 48;
  ctx.fillStyle = '#ffffff';
  ctx.fillRect(0, 0, W, H);
  const all = paths.flatMap((p) => p.pts);
  if (!all.length) {
    ctx.fillStyle = '#888';
    ctx.fillText('no trajectory', W / 2 - 30, H / 2);
    return;
  }
  let [x0, x1, y0, y1] = [Infinity, -Infinity, Infinity, -Infinity];
  for (const p of all) { x0 = Math.min(x0, p[a]); x1 = Math.max(x1, p[a]); y0 = Math.min(y0, p[b]); y1 = Math.max(y1, p[b]); }
  const span = Math.max(x1 - x0, y1 - y0, 1e-3) * 1.1;
  const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
  const scale = Math.min(W - 2 * pad, H - 2 * pad) / span;
  const px = (v) => W / 2 + (v - cx) * scale, py = (v) => H / 2 - (v - cy) * scale;
  const step = niceStep(span);
  ctx.strokeStyle = '#eeeeee';
  ctx.fillStyle = '#666';
  ctx.font = '11px sans-serif';
  ctx.lineWidth = 1;
  for (let v = Math.ceil((cx - W / 2 / scale) / step) * step; px(v) < W; v += step) {
    ctx.beginPath(); ctx.moveTo(px(v), 0); ctx.lineTo(px(v), H); ctx.stroke();
    ctx.fillText(v.toFixed(step < 0.1 ? 2 : 1), px(v) + 2, H - 4);
  }
  for (let v = Math.ceil((cy - H / 2 / scale) / step) * step; py(v) > 0; v += step) {
    ctx.beginPath(); ctx.moveTo(0, py(v)); ctx.lineTo(W, py(v)); ctx.stroke();
    ctx.fillText(v.toFixed(step < 0.1 ? 2 : 1), 2, py(v) - 2);
  }
  ctx.fillStyle = '#333';
  ctx.fillText(`${'xyz'[a]} (m) ->`, W - 60, H - 16);
  ctx.fillText(`${'xyz'[b]} (m) ^`, 8, 14);
  for (const p of paths) {
    ctx.strokeStyle = p.color;
    ctx.lineWidth = p.width;
    ctx.setLineDash(p.dash ?? []);
    ctx.beginPath();
    p.pts.forEach((q, i) => (i ? ctx.lineTo(px(q[a]), py(q[b])) : ctx.moveTo(px(q[a]), py(q[b]))));
    ctx.stroke();
  }
  ctx.setLineDash([]);
  let y = 16;
  for (const p of paths) {
    ctx.fillStyle = p.color;
    ctx.fillRect(W - 170, y - 8, 10, 10);
    ctx.fillStyle = '#333';
    ctx.fillText(p.label, W - 155, y + 1);
    y += 15;
  }
}

function renderTrajectories(runs) {
  const points = (o) => o.x.map((x, i) => [x, o.y[i], o.z[i]]);
  const paths = [];
  const withGt = runs.find((r) => r.trajectory.gt);
  if (withGt) paths.push({ label: 'ground truth', color: '#000000', width: 2, pts: points(withGt.trajectory.gt) });
  runs.forEach((r, i) => {
    if (r.trajectory.aligned) paths.push({ label: r.name, color: PALETTE[i % PALETTE.length], width: 1.5, pts: points(r.trajectory.aligned) });
  });
  if (!withGt) {  // no ground truth: the estimate in the map's frame
    runs.forEach((r, i) => {
      const f = r.trajectory.estimate_map, pts = [];
      for (let k = 0; k + 2 < f.length; k += 3) pts.push([f[k], f[k + 1], f[k + 2]]);
      paths.push({ label: `${r.name} (no ground truth)`, color: PALETTE[i % PALETTE.length], width: 1.5, pts });
    });
  }
  drawTrajectoryView(document.getElementById('traj-top'), paths, 0, 1);
  drawTrajectoryView(document.getElementById('traj-side'), paths, 0, 2);
}

function renderGallery(runs) {
  const gallery = document.getElementById('gallery');
  for (const r of runs)
    for (const p of r.pictures ?? []) {
      const fig = element('figure');
      fig.appendChild(element('img', { src: p.src, alt: p.name }));
      fig.appendChild(element('figcaption', {}, `${runs.length > 1 ? r.name + ' ' : ''}${p.name} (${p.mode === 'point_line' ? 'Point-Line' : 'Point'} mode)`));
      gallery.appendChild(fig);
    }
  if (!gallery.children.length) gallery.appendChild(element('p', { class: 'note' }, 'No annotated frames: run with --save-frames N.'));
}

// ---- 3D map (three.js) ---------------------------------------------------------------------------------------
// three.js is ES modules that import each other by relative path: each is given a blob: URL, and the import
// specifiers are pointed at them, so the modules load from the page itself.
async function loadThree() {
  const libs = JSON.parse(document.getElementById('ilslam-libs').textContent);
  const blobUrl = (src) => URL.createObjectURL(new Blob([src], { type: 'text/javascript' }));
  const core = blobUrl(libs.three_core);
  const main = blobUrl(libs.three_module.split("'./three.core.js'").join(JSON.stringify(core)));
  const orbit = blobUrl(libs.orbit_controls.split("'three'").join(JSON.stringify(main)));
  const THREE = await import(main);
  const { OrbitControls } = await import(orbit);
  return { THREE, OrbitControls };
}

function percentile(values, p) {
  const s = [...values].sort((a, b) => a - b);
  return s.length ? s[Math.min(s.length - 1, Math.floor(p * s.length))] : 0;
}

function buildMapGroup(THREE, run, colour) {
  const m = run.map ?? { points: [], colours: '', lines: [], keyframes: [] };
  const g = { points: null, lines: null, keyframes: null, trajectory: null, gt: null, group: new THREE.Group() };
  // Colours in the file are sRGB; three.js shades in linear space and converts back on output.
  const lut = new Float32Array(256).map((_, i) => { const c = i / 255; return c <= 0.04045 ? c / 12.92 : Math.pow((c + 0.055) / 1.055, 2.4); });
  const n = m.points.length / 3;
  const pos = new Float32Array(m.points), col = new Float32Array(n * 3);
  for (let i = 0; i < n * 3; ++i) col[i] = lut[parseInt(m.colours.substr(2 * i, 2), 16)];
  const pg = new THREE.BufferGeometry();
  pg.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  pg.setAttribute('color', new THREE.BufferAttribute(col, 3));
  g.points = new THREE.Points(pg, new THREE.PointsMaterial({ size: 3, sizeAttenuation: false, vertexColors: true }));
  const lg = new THREE.BufferGeometry();
  lg.setAttribute('position', new THREE.BufferAttribute(new Float32Array(m.lines), 3));
  g.lines = new THREE.LineSegments(lg, new THREE.LineBasicMaterial({ color: 0xff8c00 }));
  const traj = run.trajectory.estimate_map;
  const tg = new THREE.BufferGeometry();
  tg.setAttribute('position', new THREE.BufferAttribute(new Float32Array(traj), 3));
  g.trajectory = new THREE.Line(tg, new THREE.LineBasicMaterial({ color: new THREE.Color(colour) }));
  if (run.trajectory.gt_map) {
    const gg = new THREE.BufferGeometry();
    gg.setAttribute('position', new THREE.BufferAttribute(new Float32Array(run.trajectory.gt_map), 3));
    g.gt = new THREE.Line(gg, new THREE.LineBasicMaterial({ color: 0x9e9e9e }));
  }
  // Bounds from the map points (robust to a few far ones), else from the trajectory.
  const src = n > 0 ? m.points : traj;
  const axis = (k) => src.filter((_, i) => i % 3 === k);
  const centre = new THREE.Vector3(percentile(axis(0), 0.5), percentile(axis(1), 0.5), percentile(axis(2), 0.5));
  const d = [];
  for (let i = 0; i + 2 < src.length; i += 3) d.push(Math.hypot(src[i] - centre.x, src[i + 1] - centre.y, src[i + 2] - centre.z));
  const radius = Math.max(0.5, percentile(d, 0.9));
  // Keyframe frustums: the image corners at a depth that suits the scene's size.
  const cam = run.camera ?? { fx: 535.4, fy: 539.2, cx: 320.1, cy: 247.6, width: 640, height: 480 };
  const depth = Math.min(0.3, Math.max(0.03, radius * 0.04));
  const corners = [[0, 0], [cam.width, 0], [cam.width, cam.height], [0, cam.height]].map(
    ([u, v]) => new THREE.Vector3(((u - cam.cx) / cam.fx) * depth, ((v - cam.cy) / cam.fy) * depth, depth));
  const seg = [];
  for (const k of m.keyframes) {
    const c = new THREE.Vector3(k[0], k[1], k[2]), q = new THREE.Quaternion(k[3], k[4], k[5], k[6]);
    const w = corners.map((p) => p.clone().applyQuaternion(q).add(c));
    for (let i = 0; i < 4; ++i) seg.push(c, w[i], w[i], w[(i + 1) % 4]);
  }
  const kg = new THREE.BufferGeometry().setFromPoints(seg);
  g.keyframes = new THREE.LineSegments(kg, new THREE.LineBasicMaterial({ color: 0xff1744 }));
  for (const o of [g.points, g.lines, g.keyframes, g.trajectory, g.gt]) if (o) g.group.add(o);
  g.centre = centre;
  g.radius = radius;
  return g;
}

async function render3D(runs, threeLoading) {
  const host = document.getElementById('view3d');
  const { THREE, OrbitControls } = await threeLoading;
  mark('three');
  let renderer;
  try {
    renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  } catch (e) {
    throw new Error('the 3D view needs WebGL, which this browser does not provide: ' + e.message);
  }
  renderer.setPixelRatio(window.devicePixelRatio);
  renderer.setSize(host.clientWidth, host.clientHeight);
  renderer.setClearColor(0x10151a);
  host.appendChild(renderer.domElement);
  ilslam.canvas3d = renderer.domElement;
  const scene = new THREE.Scene();
  const camera = new THREE.PerspectiveCamera(55, host.clientWidth / host.clientHeight, 0.01, 1000);
  camera.up.set(0, -1, 0);  // the map's frame is the first camera's: y points down
  const controls = new OrbitControls(camera, renderer.domElement);
  const groups = runs.map((r, i) => buildMapGroup(THREE, r, PALETTE[i % PALETTE.length]));
  groups.forEach((g, i) => { g.group.visible = i === 0; scene.add(g.group); });
  const render = () => renderer.render(scene, camera);
  const frame = (g) => {
    controls.target.copy(g.centre);
    camera.position.copy(g.centre).add(new THREE.Vector3(0, -0.9 * g.radius, -1.9 * g.radius));
    camera.near = g.radius / 500;
    camera.far = g.radius * 100;
    camera.updateProjectionMatrix();
    controls.update();
    render();
  };
  controls.addEventListener('change', render);
  window.addEventListener('resize', () => {
    renderer.setSize(host.clientWidth, host.clientHeight);
    camera.aspect = host.clientWidth / host.clientHeight;
    camera.updateProjectionMatrix();
    render();
  });
  // Controls: which run, what to show, point size.
  const bar = document.getElementById('view3d-controls');
  let current = 0;
  if (runs.length > 1) {
    const sel = element('select', { id: 'view3d-run' });
    runs.forEach((r, i) => sel.appendChild(element('option', { value: String(i) }, r.name)));
    sel.addEventListener('change', () => {
      groups[current].group.visible = false;
      current = Number(sel.value);
      groups[current].group.visible = true;
      frame(groups[current]);
    });
    bar.appendChild(sel);
  }
  for (const [key, label] of [['points', 'map points'], ['lines', 'map lines'], ['keyframes', 'keyframes'], ['trajectory', 'trajectory'], ['gt', 'ground truth']]) {
    const id = 'toggle-' + key;
    const lab = element('label', { for: id });
    const box = element('input', { type: 'checkbox', id });
    box.checked = true;
    box.addEventListener('change', () => {
      for (const g of groups) if (g[key]) g[key].visible = box.checked;
      render();
    });
    lab.appendChild(box);
    lab.appendChild(document.createTextNode(' ' + label));
    bar.appendChild(lab);
  }
  const size = element('input', { type: 'range', min: '1', max: '8', value: '3', id: 'point-size' });
  size.addEventListener('input', () => { for (const g of groups) g.points.material.size = Number(size.value); render(); });
  const sl = element('label', { for: 'point-size' }, 'point size ');
  sl.appendChild(size);
  bar.appendChild(sl);
  const m = runs[0].map;
  bar.appendChild(element('span', { class: 'note' }, m ? `${m.points_shown} of ${m.points_total} map points shown` : 'no map.ply in the run folder'));
  frame(groups[0]);
}

async function main() {
  mark('script');
  const data = JSON.parse(document.getElementById('ilslam-data').textContent);
  const runs = data.runs;
  mark('data');
  // The modules are fetched and compiled while the plots are drawn.
  const threeLoading = loadThree();
  document.getElementById('title').textContent = runs.length > 1 ? `ilslam report: ${runs.length} runs compared` : `ilslam report: ${runs[0].name}`;
  document.getElementById('subtitle').textContent = runs.map((r) => r.dir).join(' | ');
  const starts = runs.flatMap((r) => [r.frames?.timestamp?.[0], r.modes?.t?.[0], r.trajectory.estimate_t[0]]).filter((v) => v !== undefined);
  const t0 = starts.length ? Math.min(...starts) : 0;
  renderSummary(runs);
  renderTrajectories(runs);
  renderTimeSeries(runs, t0);
  renderGallery(runs);
  mark('plots');
  await render3D(runs, threeLoading);
  mark('map');
  ilslam.openMs = performance.now();
  ilslam.ready = true;
}

main().catch((e) => {
  console.error(e);
  showError(e && e.message ? e.message : e);
});
