// Pure geometry for the views: the rig (camera centres and optical axes),
// projecting world points into a camera with its lens model, and turning a
// position covariance into the axes of an uncertainty ellipsoid / ellipse.
import type { Vec3 } from "./model";

export interface RigCamera {
  id: string;
  model: string; // kannala_brandt | pinhole_radtan | pinhole | other
  width: number;
  height: number;
  fov_deg?: number;
  fx: number;
  fy: number;
  cx: number;
  cy: number;
  k: number[]; // KB k1..k4, or radtan k1,k2,p1,p2,k3
  // camera-to-world (spec): X_world = R_wc X_cam + t_wc; null if no pose
  R_wc: number[] | null; // 9 numbers, row-major
  t_wc: Vec3 | null;
}

export interface RigView {
  cameras: RigCamera[];
  warnings: string[];
}

type Obj = Record<string, unknown>;
const isObj = (v: unknown): v is Obj => typeof v === "object" && v !== null && !Array.isArray(v);
const finite = (v: unknown): v is number => typeof v === "number" && Number.isFinite(v);

// The rig file (spec "Rig file"), as GET /api/v1/rig returns it. Cameras that
// cannot be used are left out with a warning instead of failing the view.
export function parseRig(v: unknown): RigView {
  const warnings: string[] = [];
  if (!isObj(v) || !Array.isArray(v.cameras)) {
    return { cameras: [], warnings: ["rig: no 'cameras' array"] };
  }
  const cameras: RigCamera[] = [];
  v.cameras.forEach((c, i) => {
    if (!isObj(c)) {
      warnings.push(`rig: cameras[${i}] is not an object`);
      return;
    }
    const id = typeof c.id === "string" ? c.id : `cam${i + 1}`;
    const intr = isObj(c.intrinsics) ? c.intrinsics : {};
    const width = finite(c.width) ? c.width : 1024;
    const height = finite(c.height) ? c.height : 1024;
    const fx = finite(intr.fx) ? intr.fx : width / 3;
    const fy = finite(intr.fy) ? intr.fy : fx;
    const cx = finite(intr.cx) ? intr.cx : (width - 1) / 2;
    const cy = finite(intr.cy) ? intr.cy : (height - 1) / 2;
    const kRaw = Array.isArray(intr.k) ? intr.k : Array.isArray(intr.dist) ? intr.dist : [];
    const k = kRaw.map((x) => (finite(x) ? x : 0));
    let R_wc: number[] | null = null;
    let t_wc: Vec3 | null = null;
    if (isObj(c.pose)) {
      const R = c.pose.R_wc;
      const t = c.pose.t_wc;
      if (Array.isArray(R) && R.length === 9 && R.every(finite)) R_wc = R as number[];
      if (Array.isArray(t) && t.length === 3 && t.every(finite)) t_wc = t as Vec3;
      if (!R_wc || !t_wc) warnings.push(`rig: camera ${id}: malformed pose`);
    }
    const cam: RigCamera = {
      id,
      model: typeof c.model === "string" ? c.model : "pinhole",
      width,
      height,
      fx,
      fy,
      cx,
      cy,
      k,
      R_wc: R_wc && t_wc ? R_wc : null,
      t_wc: R_wc && t_wc ? t_wc : null,
    };
    if (finite(c.fov_deg)) cam.fov_deg = c.fov_deg;
    cameras.push(cam);
  });
  return { cameras, warnings };
}

// Optical axis (camera +z) in the world: the third column of R_wc.
export function opticalAxis(R_wc: number[]): Vec3 {
  return [R_wc[2], R_wc[5], R_wc[8]];
}

// X_cam = R_wc^T (X_world - t_wc)
export function camFromWorld(cam: RigCamera, p: Vec3): Vec3 | null {
  if (!cam.R_wc || !cam.t_wc) return null;
  const R = cam.R_wc;
  const d: Vec3 = [p[0] - cam.t_wc[0], p[1] - cam.t_wc[1], p[2] - cam.t_wc[2]];
  return [
    R[0] * d[0] + R[3] * d[1] + R[6] * d[2],
    R[1] * d[0] + R[4] * d[1] + R[7] * d[2],
    R[2] * d[0] + R[5] * d[1] + R[8] * d[2],
  ];
}

function kbThetaD(cam: RigCamera, theta: number): number {
  const [k1 = 0, k2 = 0, k3 = 0, k4 = 0] = cam.k;
  const t2 = theta * theta;
  return theta * (1 + t2 * (k1 + t2 * (k2 + t2 * (k3 + t2 * k4))));
}

// A camera-frame point -> raw pixel (spec "Camera models"); null when it is
// outside the field of view (fov_deg, or behind a pinhole camera).
export function imgFromCam(cam: RigCamera, X: Vec3): [number, number] | null {
  const [x, y, z] = X;
  const r = Math.hypot(x, y);
  const theta = Math.atan2(r, z);
  if (cam.fov_deg !== undefined && theta > (cam.fov_deg * Math.PI) / 360) return null;
  if (cam.model === "kannala_brandt") {
    if (r < 1e-12) return [cam.cx, cam.cy];
    const td = kbThetaD(cam, theta);
    return [(cam.fx * td * x) / r + cam.cx, (cam.fy * td * y) / r + cam.cy];
  }
  if (z <= 1e-9) return null;
  let u = x / z;
  let v = y / z;
  if (cam.model === "pinhole_radtan") {
    const [k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0] = cam.k;
    const r2 = u * u + v * v;
    const radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const du = 2 * p1 * u * v + p2 * (r2 + 2 * u * u);
    const dv = p1 * (r2 + 2 * v * v) + 2 * p2 * u * v;
    u = u * radial + du;
    v = v * radial + dv;
  }
  return [cam.fx * u + cam.cx, cam.fy * v + cam.cy];
}

export function projectWorld(cam: RigCamera, p: Vec3): [number, number] | null {
  const X = camFromWorld(cam, p);
  return X ? imgFromCam(cam, X) : null;
}

// Radius in pixels of the image circle of a fisheye (the edge of fov_deg, or
// of 180 degrees when no fov is given), clipped to the image; for pinhole
// cameras the inscribed circle of the image.
export function imageCircleRadius(cam: RigCamera): number {
  const inscribed = Math.min(cam.width, cam.height) / 2;
  if (cam.model !== "kannala_brandt") return inscribed;
  const half = ((cam.fov_deg ?? 180) * Math.PI) / 360;
  const r = Math.min(cam.fx, cam.fy) * kbThetaD(cam, half);
  return Number.isFinite(r) && r > 0 ? Math.min(r, Math.hypot(cam.width, cam.height) / 2) : inscribed;
}

// ---- covariance -> ellipsoid ------------------------------------------------

export interface Ellipsoid {
  // Semi-axis lengths at `sigma` standard deviations, largest first, metres.
  radii: Vec3;
  // Unit axis directions (columns of the eigenvector matrix), same order.
  axes: [Vec3, Vec3, Vec3];
}

// Symmetric 3x3 eigen decomposition by cyclic Jacobi rotations (exact to
// rounding for a symmetric matrix). The input is symmetrised first; negative
// eigenvalues (a covariance that is not quite PSD) are clamped to 0.
export function symmetricEigen3(m: number[]): { values: Vec3; vectors: [Vec3, Vec3, Vec3] } {
  const a = [
    [m[0], (m[1] + m[3]) / 2, (m[2] + m[6]) / 2],
    [(m[1] + m[3]) / 2, m[4], (m[5] + m[7]) / 2],
    [(m[2] + m[6]) / 2, (m[5] + m[7]) / 2, m[8]],
  ];
  const v = [
    [1, 0, 0],
    [0, 1, 0],
    [0, 0, 1],
  ];
  for (let sweep = 0; sweep < 50; ++sweep) {
    const off = Math.abs(a[0][1]) + Math.abs(a[0][2]) + Math.abs(a[1][2]);
    const scale = Math.abs(a[0][0]) + Math.abs(a[1][1]) + Math.abs(a[2][2]);
    if (off <= 1e-15 * (scale + 1e-300)) break;
    for (let p = 0; p < 2; ++p) {
      for (let q = p + 1; q < 3; ++q) {
        if (Math.abs(a[p][q]) < 1e-300) continue;
        const theta = (a[q][q] - a[p][p]) / (2 * a[p][q]);
        const t = Math.sign(theta || 1) / (Math.abs(theta) + Math.sqrt(theta * theta + 1));
        const c = 1 / Math.sqrt(t * t + 1);
        const s = t * c;
        for (let k = 0; k < 3; ++k) {
          const akp = a[k][p];
          const akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (let k = 0; k < 3; ++k) {
          const apk = a[p][k];
          const aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
        for (let k = 0; k < 3; ++k) {
          const vkp = v[k][p];
          const vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq;
          v[k][q] = s * vkp + c * vkq;
        }
      }
    }
  }
  const order = [0, 1, 2].sort((i, j) => a[j][j] - a[i][i]);
  const values = order.map((i) => a[i][i]) as Vec3;
  const vectors = order.map((i) => [v[0][i], v[1][i], v[2][i]] as Vec3) as [Vec3, Vec3, Vec3];
  return { values, vectors };
}

export function covarianceEllipsoid(cov: number[], sigma = 2): Ellipsoid | null {
  if (cov.length !== 9 || cov.some((x) => !Number.isFinite(x))) return null;
  const { values, vectors } = symmetricEigen3(cov);
  const radii = values.map((l) => sigma * Math.sqrt(Math.max(0, l))) as Vec3;
  return { radii, axes: vectors };
}

export interface Ellipse2 {
  a: number; // semi-major, metres
  b: number; // semi-minor
  angle: number; // radians, of the major axis from +x towards +y
}

// The horizontal (x, y) marginal of a 3D covariance, for the plan view.
export function planEllipse(cov: number[], sigma = 2): Ellipse2 | null {
  if (cov.length !== 9 || cov.some((x) => !Number.isFinite(x))) return null;
  const sxx = cov[0];
  const syy = cov[4];
  const sxy = (cov[1] + cov[3]) / 2;
  const mean = (sxx + syy) / 2;
  const diff = (sxx - syy) / 2;
  const rad = Math.hypot(diff, sxy);
  const l1 = Math.max(0, mean + rad);
  const l2 = Math.max(0, mean - rad);
  return { a: sigma * Math.sqrt(l1), b: sigma * Math.sqrt(l2), angle: 0.5 * Math.atan2(2 * sxy, sxx - syy) };
}
