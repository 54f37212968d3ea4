import { describe, expect, it } from "vitest";
import {
  addCamera,
  aimCamera,
  cameraAim,
  cameraPose,
  cloneRig,
  freshId,
  lookUpRotation,
  moveCamera,
  planCentre,
  removeCamera,
  setCameraHeight,
  suggestedPose,
  type RigDoc,
} from "./proposal";

const I = [1, 0, 0, 0, 1, 0, 0, 0, 1];
const lens = { model: "kannala_brandt", width: 1024, height: 1024, fov_deg: 160, intrinsics: { fx: 300, fy: 300, cx: 511.5, cy: 511.5, k: [0, 0, 0, 0] } };
const active = {
  version: 1,
  site: { note: "kept" },
  cameras: [
    { id: "cam1", ...lens, pose: { R_wc: I, t_wc: [0, 0, 0.5] } },
    { id: "cam2", ...lens, pose: { R_wc: lookUpRotation(20, 90, 15), t_wc: [12, 0, 0.5] } },
    { id: "cam3", ...lens, pose: { R_wc: I, t_wc: [0, 12, 0.5] } },
  ],
};
const snapshot = JSON.stringify(active);

const close = (a: number[], b: number[], tol = 1e-12) => a.forEach((v, i) => expect(v).toBeCloseTo(b[i], -Math.log10(tol)));
const axis = (R: number[]) => [R[2], R[5], R[8]];
function orthonormal(R: number[]) {
  for (let i = 0; i < 3; ++i)
    for (let j = 0; j < 3; ++j) {
      const dot = R[i] * R[j] + R[3 + i] * R[3 + j] + R[6 + i] * R[6 + j];
      expect(dot).toBeCloseTo(i === j ? 1 : 0, 12);
    }
  const det = R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) + R[2] * (R[3] * R[7] - R[4] * R[6]);
  expect(det).toBeCloseTo(1, 12);
}

describe("proposal", () => {
  it("copies the rig and never changes it", () => {
    const p = cloneRig(active)!;
    const moved = moveCamera(aimCamera(setCameraHeight(p, "cam1", 3), "cam1", 30, 45), "cam2", 40, -5);
    removeCamera(addCamera(moved, { R_wc: I, t_wc: [1, 2, 3] }).rig, "cam3");
    expect(JSON.stringify(active)).toBe(snapshot);
    expect(JSON.stringify(p)).toBe(snapshot);
    expect(moved.site).toEqual({ note: "kept" }); // unknown fields are kept (spec)
    expect(cloneRig({ cameras: 3 })).toBeNull();
    expect(cloneRig(null)).toBeNull();
  });

  it("a drag moves the centre on the plan and keeps height and orientation", () => {
    const r = moveCamera(cloneRig(active)!, "cam2", 40.25, -7.5);
    expect(r.cameras[1].pose).toEqual({ R_wc: active.cameras[1].pose.R_wc, t_wc: [40.25, -7.5, 0.5] });
    expect(r.cameras[0]).toEqual(active.cameras[0]);
    expect(r.cameras[1].intrinsics).toEqual(lens.intrinsics);
    expect(setCameraHeight(r, "cam2", 4).cameras[1].pose).toEqual({ R_wc: active.cameras[1].pose.R_wc, t_wc: [40.25, -7.5, 4] });
    expect(() => moveCamera(r, "nope", 0, 0)).toThrow(/nope/);
  });

  it("aims as sim::LookUpRotation: the engine's suggested camera", () => {
    // POST /plan's suggestion on the demo layout: tilt 10 towards 225 and the
    // R_wc the engine computed (sim::LookUpRotation(10, 225, 0)).
    const engine = [
      0.9924038765061041, -0.00759612349389597, -0.12278780396897283, -0.00759612349389597, 0.9924038765061041, -0.12278780396897286,
      0.12278780396897283, 0.12278780396897286, 0.984807753012208,
    ];
    close(lookUpRotation(10, 225), engine);
    // the optical axis: tilt from the zenith towards the azimuth, clockwise from north
    close(axis(lookUpRotation(30, 90)), [0.5, 0, Math.sqrt(3) / 2]);
    close(axis(lookUpRotation(30, 0)), [0, 0.5, Math.sqrt(3) / 2]);
    const aim = cameraAim(lookUpRotation(25, 300, 40));
    expect(aim.tiltDeg).toBeCloseTo(25, 10);
    expect(aim.azimuthDeg).toBeCloseTo(300, 10);
    expect(cameraAim(I)).toEqual({ tiltDeg: 0, azimuthDeg: 0 });
  });

  it("re-aiming turns the axis the shortest way, keeping the roll", () => {
    const p = cloneRig(active)!;
    // from the zenith, LookUpRotation with the roll the camera had
    const rolled = { ...p, cameras: [{ ...p.cameras[0], pose: { R_wc: lookUpRotation(0, 0, 15), t_wc: [0, 0, 0] } }] };
    close(cameraPose(aimCamera(rolled, "cam1", 35, 200), "cam1")!.R_wc, lookUpRotation(35, 200, 15));
    // from a tilted camera: R_new R_old^T turns about an axis perpendicular to both optical axes
    const old = active.cameras[1].pose.R_wc;
    const R = cameraPose(aimCamera(p, "cam2", 35, 200), "cam2")!.R_wc;
    orthonormal(R);
    const D = (r: number, c: number) => R[3 * r] * old[3 * c] + R[3 * r + 1] * old[3 * c + 1] + R[3 * r + 2] * old[3 * c + 2];
    const turnAxis = [D(2, 1) - D(1, 2), D(0, 2) - D(2, 0), D(1, 0) - D(0, 1)];
    const dot = (a: number[], b: number[]) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    expect(Math.hypot(...turnAxis)).toBeGreaterThan(0.1);
    expect(dot(turnAxis, axis(old))).toBeCloseTo(0, 12);
    expect(dot(turnAxis, axis(R))).toBeCloseTo(0, 12);
    expect(cameraAim(R).tiltDeg).toBeCloseTo(35, 10);
    expect(cameraAim(R).azimuthDeg).toBeCloseTo(200, 10);
    for (const [t, a] of [[0, 0], [90, 45], [180, 0], [170, 10]]) {
      const Ra = cameraPose(aimCamera(p, "cam1", t, a), "cam1")!.R_wc;
      orthonormal(Ra);
      const got = cameraAim(Ra);
      expect(got.tiltDeg).toBeCloseTo(t, 9);
      if (t > 0 && t < 180) expect(got.azimuthDeg).toBeCloseTo(a, 9);
    }
  });

  it("adds a camera with the lens of the first, with a fresh id, and removes one", () => {
    const p = cloneRig(active)!;
    const { rig, id } = addCamera(p, { R_wc: lookUpRotation(10, 45), t_wc: [30, 30, 1] });
    expect(id).toBe("new1");
    expect(rig.cameras).toHaveLength(4);
    expect(rig.cameras[3].intrinsics).toEqual(lens.intrinsics);
    expect(rig.cameras[3].pose).toEqual({ R_wc: lookUpRotation(10, 45), t_wc: [30, 30, 1] });
    expect(freshId(rig)).toBe("new2");
    const fewer = removeCamera(rig, "cam2");
    expect(fewer.cameras.map((c) => c.id)).toEqual(["cam1", "cam3", "new1"]);
    expect(() => addCamera({ cameras: [] } as RigDoc, { R_wc: I, t_wc: [0, 0, 0] })).toThrow();
  });

  it("reads the suggestion's pose and the layout's centre", () => {
    const plan = { suggestion: { position: [105.4, 105.1, 0.375], R_wc: lookUpRotation(10, 225) } };
    expect(suggestedPose(plan)).toEqual({ R_wc: lookUpRotation(10, 225), t_wc: [105.4, 105.1, 0.375] });
    expect(suggestedPose({ suggestion: null })).toBeNull();
    expect(suggestedPose({ suggestion: { position: [1, 2], R_wc: I } })).toBeNull();
    expect(planCentre(cloneRig(active)!)).toEqual([4, 4]);
    expect(planCentre({ cameras: [{ id: "a" }] })).toEqual([0, 0]);
  });
});
