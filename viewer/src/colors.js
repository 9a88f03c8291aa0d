// Colour maps shared by the 3D view and its legend. The same stops are used by the PNG
// figures (src/report/figures.cpp) so a colour means the same thing in both.

const HEIGHT_STOPS = [
  [0.0, [0.267, 0.005, 0.329]],
  [0.25, [0.229, 0.322, 0.546]],
  [0.5, [0.128, 0.567, 0.551]],
  [0.75, [0.369, 0.789, 0.383]],
  [1.0, [0.993, 0.906, 0.144]],
];

// Diverging: blue (map too low) - white - red (map too high).
const ERROR_STOPS = [
  [0.0, [0.02, 0.19, 0.58]],
  [0.25, [0.26, 0.58, 0.76]],
  [0.5, [0.97, 0.97, 0.97]],
  [0.75, [0.84, 0.38, 0.30]],
  [1.0, [0.40, 0.0, 0.05]],
];

function interpolate(stops, t) {
  const u = Math.min(1, Math.max(0, t));
  for (let i = 1; i < stops.length; i++) {
    if (u <= stops[i][0]) {
      const [t0, c0] = stops[i - 1];
      const [t1, c1] = stops[i];
      const w = (u - t0) / (t1 - t0);
      return [c0[0] + w * (c1[0] - c0[0]), c0[1] + w * (c1[1] - c0[1]), c0[2] + w * (c1[2] - c0[2])];
    }
  }
  return stops[stops.length - 1][1];
}

export const heightColor = (t) => interpolate(HEIGHT_STOPS, t);
export const errorColor = (t) => interpolate(ERROR_STOPS, t);

export function gradientCss(fn) {
  const parts = [];
  for (let i = 0; i <= 10; i++) {
    const c = fn(i / 10).map((v) => Math.round(v * 255));
    parts.push(`rgb(${c[0]},${c[1]},${c[2]}) ${i * 10}%`);
  }
  return `linear-gradient(to right, ${parts.join(', ')})`;
}

export const SIDE_COLORS = { left: 0x2b7bff, right: 0xff9f1c };
export const UNSAFE_COLOR = 0xff1744;
export const REGION_COLOR = 0x00e5a0;
export const PLAN_COLOR = 0xffffff;
export const STANCE_COLOR = 0x76ff03;
