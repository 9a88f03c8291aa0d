// Decoding of the scene data that report.html carries inline (docs/formats.md "report.html").
// Large arrays travel as base64 of little-endian typed arrays; heights are quantised to uint16
// with 0xFFFF marking unknown cells.

export const UNKNOWN_U16 = 0xffff;

export function base64ToBytes(b64) {
  const bin = atob(b64);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
  return bytes;
}

export function decodeFloat32(b64) {
  if (!b64) return new Float32Array(0);
  const bytes = base64ToBytes(b64);
  return new Float32Array(bytes.buffer, bytes.byteOffset, bytes.byteLength / 4);
}

// A quantised grid: {rows, cols, resolution_m, origin: [x, y], z_offset_m, z_step_m, heights}
// -> {rows, cols, res, ox, oy, z: Float32Array (NaN = unknown), zMin, zMax}.
export function decodeGrid(grid) {
  if (!grid) return null;
  const bytes = base64ToBytes(grid.heights);
  const q = new Uint16Array(bytes.buffer, bytes.byteOffset, bytes.byteLength / 2);
  if (q.length !== grid.rows * grid.cols) {
    throw new Error(`heightmap data has ${q.length} cells, expected ${grid.rows}x${grid.cols}`);
  }
  const z = new Float32Array(q.length);
  let zMin = Infinity;
  let zMax = -Infinity;
  for (let i = 0; i < q.length; i++) {
    if (q[i] === UNKNOWN_U16) {
      z[i] = NaN;
    } else {
      const v = grid.z_offset_m + q[i] * grid.z_step_m;
      z[i] = v;
      if (v < zMin) zMin = v;
      if (v > zMax) zMax = v;
    }
  }
  if (zMin > zMax) {
    zMin = 0;
    zMax = 0;
  }
  return {
    rows: grid.rows,
    cols: grid.cols,
    res: grid.resolution_m,
    ox: grid.origin[0],
    oy: grid.origin[1],
    z,
    zMin,
    zMax,
  };
}

export function readSceneData(doc) {
  const el = doc.getElementById('footfall-data');
  if (!el) throw new Error('report.html carries no scene data (#footfall-data)');
  const scene = JSON.parse(el.textContent);
  return {
    metrics: scene.metrics || {},
    map: decodeGrid(scene.map),
    truth: decodeGrid(scene.truth),
    regions: scene.regions || [],
    steps: scene.steps || [],
    replans: scene.replans || [],
    trajectory: decodeFloat32(scene.trajectory),
    cameraTrajectory: decodeFloat32(scene.camera_trajectory),
    fovDeg: scene.camera_fov_deg || [80, 80],
    figures: scene.figures || [],
  };
}
