// Protected zones (issue 9 "Alerts"): 3D volumes, a polygon prism with an
// altitude band or a vertical cylinder. The server has no zones route yet; the
// console reads them from GET /api/v1/zones when it exists, from a "zones"
// array in the rig JSON, or from a {"type": "zones"} envelope. Accepted shape
// (docs/console.md):
//   {"id": "runway", "type": "prism", "polygon": [[x,y],...], "z_min": 0, "z_max": 120}
//   {"id": "tower", "type": "cylinder", "center": [x,y], "radius": 50, "z_min": 0, "z_max": 80}
export type Zone =
  | { id: string; type: "prism"; polygon: [number, number][]; zMin: number; zMax: number }
  | { id: string; type: "cylinder"; center: [number, number]; radius: number; zMin: number; zMax: number };

type Obj = Record<string, unknown>;
const isObj = (v: unknown): v is Obj => typeof v === "object" && v !== null && !Array.isArray(v);
const finite = (v: unknown): v is number => typeof v === "number" && Number.isFinite(v);

function band(z: Obj): [number, number] {
  let lo = finite(z.z_min) ? z.z_min : finite(z.min_z) ? z.min_z : 0;
  let hi = finite(z.z_max) ? z.z_max : finite(z.max_z) ? z.max_z : 100;
  if (Array.isArray(z.altitude) && z.altitude.length === 2 && z.altitude.every(finite)) {
    [lo, hi] = z.altitude as [number, number];
  }
  return lo <= hi ? [lo, hi] : [hi, lo];
}

function xy(v: unknown): [number, number] | null {
  if (Array.isArray(v) && v.length >= 2 && finite(v[0]) && finite(v[1])) return [v[0], v[1]];
  if (isObj(v) && finite(v.x) && finite(v.y)) return [v.x, v.y];
  return null;
}

export function parseZone(v: unknown, index: number): Zone | null {
  if (!isObj(v)) return null;
  // A zone stored by the server may wrap its definition: {"id", "json": {...}}.
  const def = isObj(v.json) ? { ...v.json, id: v.id ?? v.json.id } : typeof v.json === "string" ? safeParse(v.json, v.id) : v;
  if (!isObj(def)) return null;
  const id = typeof def.id === "string" ? def.id : typeof def.name === "string" ? def.name : `zone${index + 1}`;
  const [zMin, zMax] = band(def);
  const type = typeof def.type === "string" ? def.type : Array.isArray(def.polygon) ? "prism" : "cylinder";
  if (type === "prism" || type === "polygon") {
    const raw = Array.isArray(def.polygon) ? def.polygon : Array.isArray(def.vertices) ? def.vertices : [];
    const polygon = raw.map(xy).filter((p): p is [number, number] => p !== null);
    return polygon.length >= 3 ? { id, type: "prism", polygon, zMin, zMax } : null;
  }
  if (type === "cylinder") {
    const center = xy(def.center ?? def.centre);
    const radius = def.radius;
    return center && finite(radius) && radius > 0 ? { id, type: "cylinder", center, radius, zMin, zMax } : null;
  }
  return null;
}

function safeParse(text: string, id: unknown): unknown {
  try {
    const v = JSON.parse(text);
    return isObj(v) ? { ...v, id: id ?? v.id } : null;
  } catch {
    return null;
  }
}

export function parseZones(v: unknown): Zone[] {
  const list = Array.isArray(v) ? v : isObj(v) && Array.isArray(v.zones) ? v.zones : [];
  return list.map(parseZone).filter((z): z is Zone => z !== null);
}

// Is a world point inside the zone (for highlighting)?
export function zoneContains(z: Zone, p: [number, number, number]): boolean {
  if (p[2] < z.zMin || p[2] > z.zMax) return false;
  if (z.type === "cylinder") return Math.hypot(p[0] - z.center[0], p[1] - z.center[1]) <= z.radius;
  let inside = false;
  const poly = z.polygon;
  for (let i = 0, j = poly.length - 1; i < poly.length; j = i++) {
    const [xi, yi] = poly[i];
    const [xj, yj] = poly[j];
    if (yi > p[1] !== yj > p[1] && p[0] < ((xj - xi) * (p[1] - yi)) / (yj - yi) + xi) inside = !inside;
  }
  return inside;
}
