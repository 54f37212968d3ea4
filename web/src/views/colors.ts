// A stable, distinct colour per track id (golden-angle hue steps).
export function trackHue(id: number): number {
  return (id * 137.508 + 200) % 360;
}

export function trackColor(id: number, lightness = 60): string {
  return `hsl(${trackHue(id).toFixed(1)}, 85%, ${lightness}%)`;
}

// The same colour as a 0xRRGGBB number (three.js).
export function trackColorHex(id: number): number {
  const h = trackHue(id) / 360;
  const s = 0.85;
  const l = 0.6;
  const q = l < 0.5 ? l * (1 + s) : l + s - l * s;
  const p = 2 * l - q;
  const f = (t: number) => {
    t = (t + 1) % 1;
    if (t < 1 / 6) return p + (q - p) * 6 * t;
    if (t < 1 / 2) return q;
    if (t < 2 / 3) return p + (q - p) * (2 / 3 - t) * 6;
    return p;
  };
  const r = Math.round(f(h + 1 / 3) * 255);
  const g = Math.round(f(h) * 255);
  const b = Math.round(f(h - 1 / 3) * 255);
  return (r << 16) | (g << 8) | b;
}
