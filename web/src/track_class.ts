// The class of a track (spec "Target classes": drone, bird, aircraft,
// unknown, with class_score the probability of that class; docs/console.md
// "Classes"): how the console names, draws and filters it.

export type TargetClass = "drone" | "bird" | "aircraft" | "unknown";
export const TARGET_CLASSES: readonly TargetClass[] = ["drone", "bird", "aircraft", "unknown"];

// Anything else (a newer server's word, a missing field) is unknown.
export function parseTargetClass(v: unknown): TargetClass {
  return typeof v === "string" && (TARGET_CLASSES as readonly string[]).includes(v) ? (v as TargetClass) : "unknown";
}

// Per class: a glyph for the list and a colour for the glyph and the plan
// marker's outline. Drones stand out (red), birds are quiet (green), aircraft
// blue, unknown amber (it may be a drone the classifier did not recognise).
export const CLASS_STYLE: Record<TargetClass, { glyph: string; color: string }> = {
  drone: { glyph: "◆", color: "#ff5c5c" },
  bird: { glyph: "▾", color: "#6fd08c" },
  aircraft: { glyph: "▲", color: "#6fb4ff" },
  unknown: { glyph: "●", color: "#f0b840" },
};

export interface Classified {
  class: TargetClass;
  class_score: number;
}

// "drone 0.87"; "unknown" alone when the score is 1 (no class evidence,
// e.g. a site without classifier: docs/tracking.md "Track class").
export function classLabel(t: Classified): string {
  if (t.class === "unknown" && t.class_score >= 1) return "unknown";
  return `${t.class} ${t.class_score.toFixed(2)}`;
}

// The classes shown; all by default.
export class ClassFilter {
  private shown = new Set<TargetClass>(TARGET_CLASSES);
  shows(c: TargetClass): boolean {
    return this.shown.has(c);
  }
  set(c: TargetClass, on: boolean): void {
    if (on) this.shown.add(c);
    else this.shown.delete(c);
  }
  apply<T extends Classified>(tracks: T[]): T[] {
    return this.shown.size === TARGET_CLASSES.length ? tracks : tracks.filter((t) => this.shown.has(t.class));
  }
}

// The plan view's marker of a class at (x, y) with radius r, as a path
// (the caller fills and strokes it): drone a diamond, bird a wing-beat
// chevron, aircraft a triangle, unknown a circle.
export function classMarkerPath(ctx: CanvasRenderingContext2D, c: TargetClass, x: number, y: number, r: number): void {
  ctx.beginPath();
  switch (c) {
    case "drone":
      ctx.moveTo(x, y - r * 1.3);
      ctx.lineTo(x + r * 1.3, y);
      ctx.lineTo(x, y + r * 1.3);
      ctx.lineTo(x - r * 1.3, y);
      ctx.closePath();
      break;
    case "bird":
      ctx.moveTo(x - r * 1.5, y - r * 0.8);
      ctx.lineTo(x, y + r * 0.6);
      ctx.lineTo(x + r * 1.5, y - r * 0.8);
      ctx.lineTo(x, y - r * 0.1);
      ctx.closePath();
      break;
    case "aircraft":
      ctx.moveTo(x, y - r * 1.4);
      ctx.lineTo(x + r * 1.25, y + r * 0.9);
      ctx.lineTo(x - r * 1.25, y + r * 0.9);
      ctx.closePath();
      break;
    default:
      ctx.arc(x, y, r, 0, Math.PI * 2);
  }
}
