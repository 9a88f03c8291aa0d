// footfall run viewer: the terrain the robot built, the regions and plans it had at every
// replanning, and where its feet went. Bundled into one classic script inside report.html.

import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

import { readSceneData } from './data.js';
import {
  errorColor,
  gradientCss,
  heightColor,
  PLAN_COLOR,
  REGION_COLOR,
  SIDE_COLORS,
  STANCE_COLOR,
  UNSAFE_COLOR,
} from './colors.js';

const SOLE_LENGTH_M = 0.25;
const SOLE_WIDTH_M = 0.15;
const ERROR_RANGE_M = 0.05;  // colour saturates at +-5 cm (the controller absorbs 2-3 cm)
const LIFT_M = 0.004;        // overlays float this far above the surface to avoid z-fighting

// ---------------------------------------------------------------- geometry builders

function gridMesh(grid, colorOf) {
  const n = grid.rows * grid.cols;
  const positions = new Float32Array(n * 3);
  const colors = new Float32Array(n * 3);
  for (let r = 0; r < grid.rows; r++) {
    for (let c = 0; c < grid.cols; c++) {
      const i = r * grid.cols + c;
      const z = grid.z[i];
      positions[3 * i] = grid.ox + (c + 0.5) * grid.res;
      positions[3 * i + 1] = grid.oy + (r + 0.5) * grid.res;
      positions[3 * i + 2] = Number.isNaN(z) ? 0 : z;
      const rgb = colorOf(i);
      colors[3 * i] = rgb[0];
      colors[3 * i + 1] = rgb[1];
      colors[3 * i + 2] = rgb[2];
    }
  }
  const known = (i) => !Number.isNaN(grid.z[i]);
  const indices = [];
  for (let r = 0; r + 1 < grid.rows; r++) {
    for (let c = 0; c + 1 < grid.cols; c++) {
      const a = r * grid.cols + c;
      const b = a + 1;
      const d = a + grid.cols;
      const e = d + 1;
      if (known(a) && known(b) && known(e)) indices.push(a, b, e);
      if (known(a) && known(e) && known(d)) indices.push(a, e, d);
    }
  }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
  geometry.setAttribute('color', new THREE.BufferAttribute(colors, 3));
  geometry.setIndex(n > 65535 ? new THREE.Uint32BufferAttribute(indices, 1) : new THREE.Uint16BufferAttribute(indices, 1));
  geometry.computeVertexNormals();
  geometry.computeBoundingBox();
  return geometry;
}

function solePose(step) {
  let z = new THREE.Vector3().fromArray(step.n || [0, 0, 1]).normalize();
  if (!(z.z > 1e-6)) z = new THREE.Vector3(0, 0, 1);
  const heading = new THREE.Vector3(Math.cos(step.yaw), Math.sin(step.yaw), 0);
  const x = heading.sub(z.clone().multiplyScalar(heading.dot(z))).normalize();
  const y = new THREE.Vector3().crossVectors(z, x);
  const m = new THREE.Matrix4().makeBasis(x, y, z);
  m.setPosition(step.p[0], step.p[1], step.p[2] + LIFT_M);
  return m;
}

function soleOutline(step, color, dashed) {
  const hx = SOLE_LENGTH_M / 2;
  const hy = SOLE_WIDTH_M / 2;
  const pts = [
    new THREE.Vector3(-hx, -hy, 0), new THREE.Vector3(hx, -hy, 0), new THREE.Vector3(hx + 0.03, 0, 0),
    new THREE.Vector3(hx, hy, 0), new THREE.Vector3(-hx, hy, 0), new THREE.Vector3(-hx, -hy, 0),
  ];
  const geometry = new THREE.BufferGeometry().setFromPoints(pts);
  const material = dashed
    ? new THREE.LineDashedMaterial({ color, dashSize: 0.02, gapSize: 0.015 })
    : new THREE.LineBasicMaterial({ color });
  const line = new THREE.Line(geometry, material);
  if (dashed) line.computeLineDistances();
  line.applyMatrix4(solePose(step));
  return line;
}

function soleFill(step, color, opacity) {
  const geometry = new THREE.PlaneGeometry(SOLE_LENGTH_M, SOLE_WIDTH_M);
  const material = new THREE.MeshBasicMaterial({ color, transparent: true, opacity, side: THREE.DoubleSide, depthWrite: false });
  const mesh = new THREE.Mesh(geometry, material);
  mesh.applyMatrix4(solePose(step));
  return mesh;
}

function unsafeMark(step) {
  const h = 0.09;
  const pts = [
    new THREE.Vector3(-h, -h, 0.002), new THREE.Vector3(h, h, 0.002),
    new THREE.Vector3(-h, h, 0.002), new THREE.Vector3(h, -h, 0.002),
  ];
  const lines = new THREE.LineSegments(new THREE.BufferGeometry().setFromPoints(pts),
    new THREE.LineBasicMaterial({ color: UNSAFE_COLOR }));
  lines.applyMatrix4(solePose(step));
  return lines;
}

function regionOutlines(regions, color) {
  const group = new THREE.Group();
  const material = new THREE.LineBasicMaterial({ color });
  for (const region of regions) {
    if (!region.poly || region.poly.length < 3) continue;
    const pts = region.poly.map((v) => new THREE.Vector3(v[0], v[1], v[2] + LIFT_M));
    group.add(new THREE.LineLoop(new THREE.BufferGeometry().setFromPoints(pts), material));
  }
  return group;
}

function polyline(points, color) {
  return new THREE.Line(new THREE.BufferGeometry().setFromPoints(points), new THREE.LineBasicMaterial({ color }));
}

// Camera frustum (OpenCV axes: x right, y down, z forward) drawn 0.4 m deep.
function frustum(cam, fovDeg) {
  const depth = 0.4;
  const tx = Math.tan((fovDeg[0] * Math.PI) / 360) * depth;
  const ty = Math.tan((fovDeg[1] * Math.PI) / 360) * depth;
  const R = cam.R;
  const toWorld = (x, y, z) => new THREE.Vector3(
    cam.p[0] + R[0] * x + R[1] * y + R[2] * z,
    cam.p[1] + R[3] * x + R[4] * y + R[5] * z,
    cam.p[2] + R[6] * x + R[7] * y + R[8] * z);
  const o = toWorld(0, 0, 0);
  const c = [toWorld(-tx, -ty, depth), toWorld(tx, -ty, depth), toWorld(tx, ty, depth), toWorld(-tx, ty, depth)];
  const pts = [o, c[0], o, c[1], o, c[2], o, c[3], c[0], c[1], c[1], c[2], c[2], c[3], c[3], c[0]];
  return new THREE.LineSegments(new THREE.BufferGeometry().setFromPoints(pts), new THREE.LineBasicMaterial({ color: 0xffeb3b }));
}

function disposeGroup(group) {
  group.traverse((o) => {
    if (o.geometry) o.geometry.dispose();
    if (o.material) o.material.dispose();
  });
  group.clear();
}

// ---------------------------------------------------------------- UI helpers

const fmt = (v, digits = 2) => (typeof v === 'number' && Number.isFinite(v) ? v.toFixed(digits) : '–');

function statsRows(m) {
  const rows = [
    ['course', m.course || '–'],
    ['perception', m.perception || '–'],
    ['completed', m.completed ? 'yes' : 'no'],
    ['steps', m.steps],
    ['unsafe steps', m.unsafe_steps],
    ['stops', m.stops],
    ['late plans', m.late_plans],
    ['distance', `${fmt(m.distance_m)} m`],
    ['mean speed', `${fmt(m.mean_speed_mps, 3)} m/s`],
  ];
  if (m.latency_ms) rows.push(['liftoff → plan', `p50 ${fmt(m.latency_ms.p50, 1)} / p95 ${fmt(m.latency_ms.p95, 1)} / max ${fmt(m.latency_ms.max, 1)} ms`]);
  if (m.map_error_m) rows.push(['map error', `mean ${fmt(m.map_error_m.mean * 1000, 1)} mm, std ${fmt(m.map_error_m.std * 1000, 1)} mm`]);
  if (m.lidar_map_error_m) rows.push(['LIDAR error', `mean ${fmt(m.lidar_map_error_m.mean * 1000, 1)} mm, std ${fmt(m.lidar_map_error_m.std * 1000, 1)} mm`]);
  if (typeof m.state_drift_m === 'number') rows.push(['state drift', `${fmt(m.state_drift_m * 100, 1)} cm`]);
  return rows;
}

function el(tag, attrs = {}, text = '') {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text) e.textContent = text;
  return e;
}

// ---------------------------------------------------------------- the viewer

function start() {
  const data = readSceneData(document);
  const container = document.getElementById('view');
  const canvas = document.createElement('canvas');
  const gl = canvas.getContext('webgl2', { antialias: true, preserveDrawingBuffer: true });
  if (!gl) {
    container.appendChild(el('p', { class: 'nogl' }, 'This browser offers no WebGL 2: the 3D view is unavailable (the figures below still are).'));
    window.footfallViewer = { ready: true, webgl: false };
    return;
  }
  container.appendChild(canvas);
  const renderer = new THREE.WebGLRenderer({ canvas, context: gl, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setClearColor(0x1d2229);

  const scene = new THREE.Scene();
  scene.add(new THREE.HemisphereLight(0xffffff, 0x404048, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 1.6);
  sun.position.set(-2, -3, 6);
  scene.add(sun);

  const camera = new THREE.PerspectiveCamera(45, 1, 0.01, 200);
  camera.up.set(0, 0, 1);
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.enableDamping = false;

  const render = () => renderer.render(scene, camera);
  controls.addEventListener('change', render);

  // Terrain, coloured by height or by error against ground truth.
  const map = data.map;
  const truth = data.truth;
  const span = Math.max(map.zMax - map.zMin, 1e-3);
  const byHeight = (i) => heightColor((map.z[i] - map.zMin) / span);
  const byError = (i) => {
    const e = truth ? map.z[i] - truth.z[i] : NaN;
    return Number.isNaN(e) ? [0.45, 0.45, 0.45] : errorColor(0.5 + e / (2 * ERROR_RANGE_M));
  };
  const terrainGeometry = gridMesh(map, byHeight);
  const terrain = new THREE.Mesh(terrainGeometry,
    new THREE.MeshLambertMaterial({ vertexColors: true, side: THREE.DoubleSide }));
  scene.add(terrain);
  const colorsFor = (fn) => {
    const attr = terrainGeometry.getAttribute('color');
    for (let i = 0; i < map.rows * map.cols; i++) {
      const rgb = fn(i);
      attr.setXYZ(i, rgb[0], rgb[1], rgb[2]);
    }
    attr.needsUpdate = true;
  };

  let truthMesh = null;
  if (truth) {
    truthMesh = new THREE.Mesh(gridMesh(truth, () => [0.8, 0.8, 0.82]),
      new THREE.MeshLambertMaterial({ color: 0xd0d0d8, wireframe: true, transparent: true, opacity: 0.35 }));
    truthMesh.visible = false;
    scene.add(truthMesh);
  }

  // Executed footsteps (all of them; the ones after the selected replanning are faded).
  const executed = new THREE.Group();
  scene.add(executed);
  const stepObjects = data.steps.map((s) => {
    const color = SIDE_COLORS[s.side] ?? 0xffffff;
    const group = new THREE.Group();
    group.add(soleFill(s, color, 0.55));
    group.add(soleOutline(s, s.safe ? color : UNSAFE_COLOR, false));
    if (!s.safe) group.add(unsafeMark(s));
    executed.add(group);
    return { step: s, group };
  });

  // Trajectory.
  const trajPoints = [];
  for (let i = 0; i + 3 < data.trajectory.length; i += 4) {
    trajPoints.push(new THREE.Vector3(data.trajectory[i + 1], data.trajectory[i + 2], data.trajectory[i + 3]));
  }
  if (trajPoints.length > 1) scene.add(polyline(trajPoints, 0xe0e0e0));

  const finalRegions = regionOutlines(data.regions, REGION_COLOR);
  scene.add(finalRegions);
  const moment = new THREE.Group();  // regions, plan, stance and frustum of the selected replanning
  scene.add(moment);

  // Frame the whole terrain from behind and above the start.
  const box = terrainGeometry.boundingBox.clone();
  if (box.isEmpty()) box.set(new THREE.Vector3(-1, -1, 0), new THREE.Vector3(1, 1, 0.1));
  const center = box.getCenter(new THREE.Vector3());
  const size = box.getSize(new THREE.Vector3());
  const radius = Math.max(size.x, size.y, 0.5) * 0.62;
  controls.target.copy(center);
  camera.position.set(center.x - radius * 0.9, center.y - radius * 1.1, center.z + radius * 1.05);
  camera.near = radius / 100;
  camera.far = radius * 50;

  // Panel: stats, legend, toggles, timeline.
  const stats = document.getElementById('stats');
  const table = el('table');
  for (const [k, v] of statsRows(data.metrics)) {
    const tr = el('tr');
    tr.appendChild(el('th', {}, k));
    tr.appendChild(el('td', {}, String(v)));
    table.appendChild(tr);
  }
  stats.appendChild(table);

  const legendBar = document.getElementById('legend-bar');
  const legendLo = document.getElementById('legend-lo');
  const legendHi = document.getElementById('legend-hi');
  const legendTitle = document.getElementById('legend-title');
  let colorMode = 'height';
  const setColorMode = (mode) => {
    colorMode = mode === 'error' && truth ? 'error' : 'height';
    colorsFor(colorMode === 'error' ? byError : byHeight);
    legendBar.style.background = gradientCss(colorMode === 'error' ? errorColor : heightColor);
    if (colorMode === 'error') {
      legendTitle.textContent = 'height error (map − ground truth)';
      legendLo.textContent = `−${ERROR_RANGE_M * 100} cm`;
      legendHi.textContent = `+${ERROR_RANGE_M * 100} cm`;
    } else {
      legendTitle.textContent = 'height';
      legendLo.textContent = `${fmt(map.zMin)} m`;
      legendHi.textContent = `${fmt(map.zMax)} m`;
    }
    render();
  };
  const colorSelect = document.getElementById('color-mode');
  if (!truth) colorSelect.querySelector('option[value=error]').disabled = true;
  colorSelect.addEventListener('change', () => setColorMode(colorSelect.value));

  const truthToggle = document.getElementById('show-truth');
  truthToggle.disabled = !truth;
  truthToggle.addEventListener('change', () => {
    if (truthMesh) truthMesh.visible = truthToggle.checked;
    render();
  });
  const regionsToggle = document.getElementById('show-regions');
  const stepsToggle = document.getElementById('show-steps');
  stepsToggle.addEventListener('change', () => {
    executed.visible = stepsToggle.checked;
    render();
  });

  const slider = document.getElementById('timeline');
  const label = document.getElementById('timeline-label');
  const replans = data.replans;
  slider.min = '0';
  slider.max = String(replans.length);
  slider.step = '1';
  slider.value = String(replans.length);
  slider.disabled = replans.length === 0;

  let current = { value: replans.length, regions: data.regions.length, planSteps: 0, visibleSteps: data.steps.length };
  const setTimeline = (value) => {
    const v = Math.max(0, Math.min(replans.length, Math.round(Number(value))));
    disposeGroup(moment);
    const atEnd = v === replans.length;
    const time = atEnd ? Infinity : replans[v].time_s;
    let visibleSteps = 0;
    for (const { step, group } of stepObjects) {
      const done = step.t <= time;
      visibleSteps += done ? 1 : 0;
      group.traverse((o) => {
        if (o.material) {
          o.material.transparent = true;
          o.material.opacity = done ? (o.isMesh ? 0.55 : 1.0) : 0.12;
        }
      });
    }
    finalRegions.visible = atEnd && regionsToggle.checked;
    let regionCount = data.regions.length;
    let planSteps = 0;
    if (atEnd) {
      label.textContent = `end of run: ${data.steps.length} steps executed, ${data.regions.length} regions in the final map`;
    } else {
      const r = replans[v];
      const regions = regionOutlines(r.regions, REGION_COLOR);
      regions.visible = regionsToggle.checked;
      moment.add(regions);
      for (const s of r.stance) moment.add(soleOutline(s, STANCE_COLOR, false));
      r.plan.forEach((s) => moment.add(soleOutline(s, PLAN_COLOR, true)));
      if (r.plan.length > 0) {
        moment.add(polyline(r.plan.map((s) => new THREE.Vector3(s.p[0], s.p[1], s.p[2] + 2 * LIFT_M)), PLAN_COLOR));
      }
      if (r.cam) moment.add(frustum(r.cam, data.fovDeg));
      regionCount = r.regions.length;
      planSteps = r.plan.length;
      const verdict = r.accepted ? 'accepted' : r.late ? 'late, dropped' : 'rejected';
      label.textContent = `replanning ${v + 1}/${replans.length} at t = ${fmt(r.time_s)} s (${r.swing_side} liftoff): ` +
        `${r.regions.length} regions, ${r.plan.length} planned steps, ${fmt(r.latency_ms, 1)} ms, ${verdict}`;
    }
    slider.value = String(v);
    current = { value: v, regions: regionCount, planSteps, visibleSteps };
    render();
  };
  slider.addEventListener('input', () => setTimeline(slider.value));
  regionsToggle.addEventListener('change', () => setTimeline(slider.value));
  document.getElementById('prev').addEventListener('click', () => setTimeline(Number(slider.value) - 1));
  document.getElementById('next').addEventListener('click', () => setTimeline(Number(slider.value) + 1));

  const resize = () => {
    const w = Math.max(1, container.clientWidth);
    const h = Math.max(1, container.clientHeight);
    renderer.setSize(w, h, false);
    canvas.style.width = `${w}px`;
    canvas.style.height = `${h}px`;
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    render();
  };
  window.addEventListener('resize', resize);
  controls.update();
  setColorMode('height');
  setTimeline(replans.length);
  resize();

  // A small handle for scripted checks (tests drive the page through it and the DOM).
  window.footfallViewer = {
    ready: true,
    webgl: true,
    readyMs: performance.now(),
    replanCount: replans.length,
    setTimeline,
    setColorMode,
    state: () => ({ ...current, colorMode, triangles: terrainGeometry.index.count / 3 }),
  };
}

function main() {
  try {
    start();
  } catch (err) {
    const view = document.getElementById('view');
    if (view) view.appendChild(el('p', { class: 'nogl' }, `The 3D view failed: ${err.message}`));
    throw err;
  }
}

if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', main);
else main();
