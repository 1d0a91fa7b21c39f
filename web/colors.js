// Colours: an object's display colour from its colour word (or its rgb), role outlines, and the heatmap's scale.

/** Outline colour of each role an object can play (tree roles, and the teach mode's `member`). */
export const ROLE_COLORS = { subject: '#ff9f1c', reference: '#2ec4b6', members: '#e056fd', member: '#e056fd' };

const NAMED = {
  red: [220, 50, 47],
  green: [60, 170, 70],
  blue: [45, 110, 220],
  yellow: [235, 200, 40],
  orange: [245, 140, 30],
  purple: [140, 80, 190],
  violet: [150, 90, 210],
  pink: [240, 130, 180],
  brown: [140, 90, 50],
  gray: [140, 140, 140],
  grey: [140, 140, 140],
  white: [240, 240, 240],
  black: [40, 40, 40],
  cyan: [40, 190, 200],
  magenta: [210, 60, 170],
  teal: [30, 140, 140],
  gold: [212, 175, 55],
  silver: [192, 192, 192],
  navy: [30, 40, 120],
  olive: [128, 128, 0],
  maroon: [128, 30, 40],
  beige: [225, 210, 170],
  lime: [150, 220, 50],
  indigo: [75, 40, 150],
  tan: [210, 180, 140],
};

function hashColor(word) {
  let h = 2166136261;
  for (const ch of word) h = Math.imul(h ^ ch.charCodeAt(0), 16777619) >>> 0;
  const hue = h % 360;
  return hslToRgb(hue / 360, 0.55, 0.55);
}

function hslToRgb(h, s, l) {
  const f = (n) => {
    const k = (n + h * 12) % 12;
    const a = s * Math.min(l, 1 - l);
    return Math.round(255 * (l - a * Math.max(-1, Math.min(k - 3, 9 - k, 1))));
  };
  return [f(0), f(8), f(4)];
}

/** Display colour [r, g, b] of an object: its `rgb`, else its colour word ("light blue" works). */
export function colorOf(object) {
  if (Array.isArray(object.rgb) && object.rgb.length === 3) return object.rgb;
  const word = String(object.color || '').toLowerCase().trim();
  if (NAMED[word]) return NAMED[word];
  const parts = word.split(/[\s_-]+/);
  const base = parts[parts.length - 1];
  if (NAMED[base]) {
    const rgb = NAMED[base];
    if (parts.includes('light')) return rgb.map((c) => Math.round(c + (255 - c) * 0.45));
    if (parts.includes('dark')) return rgb.map((c) => Math.round(c * 0.6));
    return rgb;
  }
  return hashColor(word || 'unknown');
}

/** CSS colour of [r, g, b] with alpha. */
export function css(rgb, alpha = 1) {
  return alpha >= 1 ? `rgb(${rgb[0]}, ${rgb[1]}, ${rgb[2]})` : `rgba(${rgb[0]}, ${rgb[1]}, ${rgb[2]}, ${alpha})`;
}

/** Black or white, whichever reads better on `rgb`. */
export function textColorOn(rgb) {
  const luminance = 0.299 * rgb[0] + 0.587 * rgb[1] + 0.114 * rgb[2];
  return luminance > 150 ? '#111' : '#fff';
}

// Stops of a perceptual dark-blue -> teal -> yellow ramp (close to viridis).
const RAMP = [
  [68, 1, 84],
  [59, 82, 139],
  [33, 145, 140],
  [94, 201, 98],
  [253, 231, 37],
];

/** Heatmap colour of t ∈ [0, 1] (0 = low energy, dark). */
export function heatColor(t) {
  const x = Math.min(1, Math.max(0, Number.isFinite(t) ? t : 1)) * (RAMP.length - 1);
  const i = Math.min(RAMP.length - 2, Math.floor(x));
  const f = x - i;
  return RAMP[i].map((c, k) => Math.round(c + (RAMP[i + 1][k] - c) * f));
}
