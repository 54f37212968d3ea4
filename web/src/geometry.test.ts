import { describe, expect, it } from "vitest";
import { covarianceEllipsoid, imageCircleRadius, imgFromCam, opticalAxis, parseRig, planEllipse, projectWorld, symmetricEigen3 } from "./geometry";
import type { Vec3 } from "./model";

// deterministic LCG
function rng(seed: number) {
  let s = seed >>> 0;
  return () => ((s = (1664525 * s + 1013904223) >>> 0) / 2 ** 32);
}

function rotation(ax: number, ay: number, az: number): number[][] {
  const [ca, sa, cb, sb, cc, sc] = [Math.cos(ax), Math.sin(ax), Math.cos(ay), Math.sin(ay), Math.cos(az), Math.sin(az)];
  const Rx = [[1, 0, 0], [0, ca, -sa], [0, sa, ca]];
  const Ry = [[cb, 0, sb], [0, 1, 0], [-sb, 0, cb]];
  const Rz = [[cc, -sc, 0], [sc, cc, 0], [0, 0, 1]];
  const mul = (A: number[][], B: number[][]) => A.map((r) => [0, 1, 2].map((j) => r[0] * B[0][j] + r[1] * B[1][j] + r[2] * B[2][j]));
  return mul(Rz, mul(Ry, Rx));
}

// R diag(d) R^T, row-major 9 numbers
function covFrom(R: number[][], d: Vec3): number[] {
  const out: number[] = [];
  for (let i = 0; i < 3; ++i) for (let j = 0; j < 3; ++j) out.push(R[i][0] * d[0] * R[j][0] + R[i][1] * d[1] * R[j][1] + R[i][2] * d[2] * R[j][2]);
  return out;
}

const SPEC_RIG = {
  version: 1,
  cameras: [
    {
      id: "cam1",
      model: "kannala_brandt",
      width: 1024,
      height: 1024,
      fov_deg: 150,
      intrinsics: { fx: 391.2, fy: 391.0, cx: 512.3, cy: 511.8, k: [0.01, -0.002, 0.0, 0.0] },
      pose: { R_wc: [1, 0, 0, 0, 1, 0, 0, 0, 1], t_wc: [0, 0, 0] },
    },
  ],
};

describe("symmetricEigen3", () => {
  it("recovers eigenvalues and eigenvectors of random rotated covariances", () => {
    const r = rng(7);
    for (let trial = 0; trial < 200; ++trial) {
      const R = rotation(r() * 6.3, r() * 6.3, r() * 6.3);
      const d = [r() * 10 + 0.01, r() * 10 + 0.01, r() * 10 + 0.01] as Vec3;
      const { values, vectors } = symmetricEigen3(covFrom(R, d));
      const sorted = [...d].sort((a, b) => b - a);
      for (let i = 0; i < 3; ++i) expect(values[i]).toBeCloseTo(sorted[i], 9);
      // M v = lambda v for each pair, and unit vectors
      const M = covFrom(R, d);
      for (let i = 0; i < 3; ++i) {
        const v = vectors[i];
        expect(Math.hypot(...v)).toBeCloseTo(1, 12);
        for (let k = 0; k < 3; ++k) {
          const mv = M[3 * k] * v[0] + M[3 * k + 1] * v[1] + M[3 * k + 2] * v[2];
          expect(mv).toBeCloseTo(values[i] * v[k], 8);
        }
      }
    }
  });

  it("handles a diagonal and a degenerate matrix", () => {
    expect(symmetricEigen3([4, 0, 0, 0, 9, 0, 0, 0, 1]).values).toEqual([9, 4, 1]);
    const e = symmetricEigen3([1, 1, 0, 1, 1, 0, 0, 0, 0]); // eigenvalues 2, 0, 0
    expect(e.values[0]).toBeCloseTo(2, 12);
    expect(Math.abs(e.vectors[0][0])).toBeCloseTo(Math.SQRT1_2, 12);
  });
});

describe("covarianceEllipsoid", () => {
  it("gives sigma * sqrt(eigenvalue) semi-axes along the principal directions", () => {
    const R = rotation(0.3, -0.2, 1.1);
    const e = covarianceEllipsoid(covFrom(R, [4, 1, 0.25]), 2);
    expect(e).not.toBeNull();
    expect(e!.radii[0]).toBeCloseTo(4, 10);
    expect(e!.radii[1]).toBeCloseTo(2, 10);
    expect(e!.radii[2]).toBeCloseTo(1, 10);
    // largest axis = first column of R (up to sign)
    const dot = e!.axes[0][0] * R[0][0] + e!.axes[0][1] * R[1][0] + e!.axes[0][2] * R[2][0];
    expect(Math.abs(dot)).toBeCloseTo(1, 10);
  });

  it("rejects malformed input and clamps tiny negative eigenvalues", () => {
    expect(covarianceEllipsoid([1, 2, 3])).toBeNull();
    expect(covarianceEllipsoid([1, 0, 0, 0, NaN, 0, 0, 0, 1])).toBeNull();
    expect(covarianceEllipsoid([1, 0, 0, 0, 1, 0, 0, 0, -1e-12])!.radii[2]).toBe(0);
  });
});

describe("planEllipse", () => {
  it("matches the horizontal marginal of a rotated covariance", () => {
    const h = 0.7;
    const R = rotation(0, 0, h);
    const e = planEllipse(covFrom(R, [9, 1, 100]), 1)!;
    expect(e.a).toBeCloseTo(3, 10);
    expect(e.b).toBeCloseTo(1, 10);
    expect(e.angle).toBeCloseTo(h, 10);
  });
});

describe("rig and projection", () => {
  it("parses the spec's example rig", () => {
    const rig = parseRig(SPEC_RIG);
    expect(rig.warnings).toEqual([]);
    expect(rig.cameras[0]).toMatchObject({ id: "cam1", model: "kannala_brandt", fx: 391.2, cy: 511.8, fov_deg: 150, t_wc: [0, 0, 0] });
    expect(opticalAxis(rig.cameras[0].R_wc!)).toEqual([0, 0, 1]);
  });

  it("warns about, but keeps, cameras with a malformed pose", () => {
    const rig = parseRig({ cameras: [{ id: "a", pose: { R_wc: [1, 2], t_wc: [0, 0, 0] } }, 5] });
    expect(rig.cameras.length).toBe(1);
    expect(rig.cameras[0].R_wc).toBeNull();
    expect(rig.warnings.length).toBe(2);
    expect(parseRig(null).cameras).toEqual([]);
  });

  it("projects with the Kannala-Brandt angle form, also past 90 degrees", () => {
    const cam = { ...parseRig(SPEC_RIG).cameras[0], fov_deg: 200 };
    const k = [0.01, -0.002, 0, 0];
    for (const thetaDeg of [0, 10, 45, 80, 95]) {
      const th = (thetaDeg * Math.PI) / 180;
      const phi = 0.4;
      const X: Vec3 = [Math.sin(th) * Math.cos(phi), Math.sin(th) * Math.sin(phi), Math.cos(th)];
      const uv = imgFromCam(cam, X)!;
      const td = th * (1 + k[0] * th ** 2 + k[1] * th ** 4);
      expect(uv[0]).toBeCloseTo(391.2 * td * Math.cos(phi) + 512.3, 9);
      expect(uv[1]).toBeCloseTo(391.0 * td * Math.sin(phi) + 511.8, 9);
    }
    // outside fov_deg (150 -> 75 degrees half angle): not visible
    expect(imgFromCam(parseRig(SPEC_RIG).cameras[0], [Math.sin(1.4), 0, Math.cos(1.4)])).toBeNull();
  });

  it("uses camera-to-world poses: X_cam = R_wc^T (X - t_wc)", () => {
    // camera at (10,0,0) whose optical axis is world +x: R_wc columns x_c=(0,1,0)... pick
    // z_c = +x_w, x_c = +y_w, y_c = +z_w (right-handed: x_c cross y_c = z_c)
    const cam = {
      ...parseRig(SPEC_RIG).cameras[0],
      model: "pinhole",
      fov_deg: undefined,
      fx: 100,
      fy: 100,
      cx: 50,
      cy: 50,
      R_wc: [0, 0, 1, 1, 0, 0, 0, 1, 0],
      t_wc: [10, 0, 0] as Vec3,
    };
    expect(opticalAxis(cam.R_wc)).toEqual([1, 0, 0]);
    // a point 5 m ahead, 1 m to world +y (= camera x) and 0.5 m up (= camera y)
    const uv = projectWorld(cam, [15, 1, 0.5])!;
    expect(uv[0]).toBeCloseTo(50 + (100 * 1) / 5, 12);
    expect(uv[1]).toBeCloseTo(50 + (100 * 0.5) / 5, 12);
    expect(projectWorld(cam, [5, 0, 0])).toBeNull(); // behind a pinhole camera
  });

  it("radtan distortion as OpenCV applies it", () => {
    const cam = { ...parseRig(SPEC_RIG).cameras[0], model: "pinhole_radtan", fov_deg: undefined, k: [0.1, 0.01, 0.001, 0.002, 0.0005] };
    const [x, y] = [0.3, -0.2];
    const r2 = x * x + y * y;
    const radial = 1 + 0.1 * r2 + 0.01 * r2 * r2 + 0.0005 * r2 ** 3;
    const xd = x * radial + 2 * 0.001 * x * y + 0.002 * (r2 + 2 * x * x);
    const yd = y * radial + 0.001 * (r2 + 2 * y * y) + 2 * 0.002 * x * y;
    const uv = imgFromCam(cam, [x * 2, y * 2, 2])!;
    expect(uv[0]).toBeCloseTo(391.2 * xd + 512.3, 9);
    expect(uv[1]).toBeCloseTo(391.0 * yd + 511.8, 9);
  });

  it("image circle of a fisheye is fx * theta_d(fov/2)", () => {
    const cam = parseRig(SPEC_RIG).cameras[0];
    const half = (75 * Math.PI) / 180;
    const td = half * (1 + 0.01 * half ** 2 - 0.002 * half ** 4);
    expect(imageCircleRadius(cam)).toBeCloseTo(391.0 * td, 9);
    expect(imageCircleRadius({ ...cam, model: "pinhole", width: 640, height: 480 })).toBe(240);
  });
});
