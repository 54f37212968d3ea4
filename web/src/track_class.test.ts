import { describe, expect, it } from "vitest";
import { ClassFilter, classLabel, classMarkerPath, parseTargetClass, TARGET_CLASSES } from "./track_class";

describe("track classes", () => {
  it("parses the four words, anything else is unknown", () => {
    for (const c of TARGET_CLASSES) expect(parseTargetClass(c)).toBe(c);
    expect(parseTargetClass("plane")).toBe("unknown");
    expect(parseTargetClass(undefined)).toBe("unknown");
    expect(parseTargetClass(3)).toBe("unknown");
  });

  it("labels a class with its score, an unclassified track as unknown alone", () => {
    expect(classLabel({ class: "drone", class_score: 0.8671 })).toBe("drone 0.87");
    expect(classLabel({ class: "unknown", class_score: 0.62 })).toBe("unknown 0.62");
    expect(classLabel({ class: "unknown", class_score: 1 })).toBe("unknown");
  });

  it("filters tracks by class and keeps their order", () => {
    const tracks = [
      { id: 1, class: "drone" as const, class_score: 0.9 },
      { id: 2, class: "bird" as const, class_score: 0.8 },
      { id: 3, class: "unknown" as const, class_score: 1 },
      { id: 4, class: "bird" as const, class_score: 0.7 },
    ];
    const f = new ClassFilter();
    expect(f.apply(tracks).map((t) => t.id)).toEqual([1, 2, 3, 4]);
    f.set("bird", false);
    expect(f.shows("bird")).toBe(false);
    expect(f.apply(tracks).map((t) => t.id)).toEqual([1, 3]);
    f.set("drone", false);
    f.set("unknown", false);
    expect(f.apply(tracks)).toEqual([]);
    f.set("bird", true);
    expect(f.apply(tracks).map((t) => t.id)).toEqual([2, 4]);
  });

  it("draws a different marker per class", () => {
    // A recording 2D context: which path calls each class makes.
    const calls = (c: (typeof TARGET_CLASSES)[number]) => {
      const log: string[] = [];
      const ctx = new Proxy({}, { get: (_, name) => (...args: number[]) => log.push(`${String(name)}(${args.map((a) => a.toFixed(1)).join(",")})`) });
      classMarkerPath(ctx as unknown as CanvasRenderingContext2D, c, 10, 20, 4);
      return log.join(" ");
    };
    const paths = TARGET_CLASSES.map(calls);
    expect(new Set(paths).size).toBe(4);
    expect(paths[0]).toBe("beginPath() moveTo(10.0,14.8) lineTo(15.2,20.0) lineTo(10.0,25.2) lineTo(4.8,20.0) closePath()");
    expect(paths[3]).toContain("arc(10.0,20.0,4.0,0.0,6.3)");
  });
});
