// Plan view (top-down, x east / y north, 2D canvas): cameras with their
// optical axes, zones, tracks with trails, the 2-sigma horizontal uncertainty
// ellipse and the velocity vector; under them, when asked, the coverage
// layer (the bound on the position error at one altitude, docs/console.md).
// With `onCameraDrag` (the planner's proposal) a camera is dragged instead of
// the view panned. Works without WebGL.
import { coverageImage, logFraction, rampColor, type CoverageSlice } from "../coverage";
import { opticalAxis, planEllipse } from "../geometry";
import { CLASS_STYLE, classLabel, classMarkerPath } from "../track_class";
import { trackColor } from "./colors";
import { sceneBounds, type SceneData, type SceneView } from "./scene_data";

export interface PlanViewOptions {
  // Called while a camera is dragged (world x, y of the pointer) and once
  // more with done = true when it is let go; without it drags pan.
  onCameraDrag?: (id: string, x: number, y: number, done: boolean) => void;
  fitCoverage?: boolean; // fit frames the coverage square too
}

const CAMERA_GRAB_PX = 12;

export class PlanView implements SceneView {
  private canvas: HTMLCanvasElement;
  private ctx: CanvasRenderingContext2D | null;
  private data: SceneData | null = null;
  private center: [number, number] = [0, 0];
  private scale = 4; // pixels per metre
  private fitted = false;
  private resizeObserver: ResizeObserver;
  private userMoved = false; // after a pan or zoom the view stops following
  private drag: { x: number; y: number; cx: number; cy: number } | null = null;
  private coverageCanvas: { slice: CoverageSlice; canvas: HTMLCanvasElement } | null = null;
  private cameraDrag: string | null = null; // the camera being dragged
  private fittedCoverage = false;

  constructor(
    private host: HTMLElement,
    private options: PlanViewOptions = {},
  ) {
    this.canvas = document.createElement("canvas");
    this.canvas.className = "view-canvas";
    host.appendChild(this.canvas);
    this.ctx = this.canvas.getContext("2d");
    this.canvas.addEventListener("wheel", (e) => {
      e.preventDefault();
      this.scale *= Math.exp(-e.deltaY * 0.001);
      this.scale = Math.min(500, Math.max(0.01, this.scale));
      this.userMoved = true;
      this.draw();
    });
    this.canvas.addEventListener("pointerdown", (e) => {
      this.cameraDrag = this.options.onCameraDrag ? this.cameraAt(e) : null;
      if (this.cameraDrag) this.canvas.setPointerCapture?.(e.pointerId);
      else this.drag = { x: e.clientX, y: e.clientY, cx: this.center[0], cy: this.center[1] };
    });
    window.addEventListener("pointerup", this.onPointerUp);
    this.canvas.addEventListener("pointermove", (e) => {
      if (this.cameraDrag) {
        this.options.onCameraDrag?.(this.cameraDrag, ...this.toWorld(e), false);
        return;
      }
      if (!this.drag) return;
      this.center = [
        this.drag.cx - (e.clientX - this.drag.x) / this.scale,
        this.drag.cy + (e.clientY - this.drag.y) / this.scale,
      ];
      this.userMoved = true;
      this.draw();
    });
    this.canvas.addEventListener("dblclick", () => this.fit());
    this.resizeObserver = new ResizeObserver(() => {
      this.resize();
      if (!this.userMoved) this.fit();
    });
    this.resizeObserver.observe(host);
    this.resize();
  }

  update(data: SceneData): void {
    this.data = data;
    if (this.options.fitCoverage && data.coverage && !this.fittedCoverage && !this.userMoved) {
      this.fittedCoverage = true;
      this.fit();
    } else if (!this.fitted && (data.cameras.length > 0 || data.tracks.length > 0)) this.fit();
    else if (!this.userMoved && data.tracks.some((t) => !this.visible(t.position[0], t.position[1]))) this.fit();
    this.draw();
  }

  private visible(x: number, y: number): boolean {
    const [px, py] = this.toPx(x, y);
    const m = 20;
    return px >= m && py >= m && px <= this.canvas.clientWidth - m && py <= this.canvas.clientHeight - m;
  }

  fit(): void {
    this.userMoved = false;
    if (!this.data) return;
    const { min, max } = sceneBounds(this.data);
    const s = this.data.coverage;
    if (this.options.fitCoverage && s) {
      min[0] = Math.min(min[0], s.xMin);
      min[1] = Math.min(min[1], s.yMin);
      max[0] = Math.max(max[0], s.xMin + s.n * s.step);
      max[1] = Math.max(max[1], s.yMin + s.n * s.step);
    }
    const w = this.canvas.clientWidth || 400;
    const h = this.canvas.clientHeight || 300;
    this.center = [(min[0] + max[0]) / 2, (min[1] + max[1]) / 2];
    this.scale = Math.min(w / Math.max(1, max[0] - min[0]), h / Math.max(1, max[1] - min[1]));
    this.fitted = true;
    this.draw();
  }

  resize(): void {
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, this.host.clientWidth);
    const h = Math.max(1, this.host.clientHeight);
    this.canvas.width = Math.round(w * dpr);
    this.canvas.height = Math.round(h * dpr);
    this.canvas.style.width = `${w}px`;
    this.canvas.style.height = `${h}px`;
    this.draw();
  }

  private onPointerUp = (e: PointerEvent): void => {
    this.drag = null;
    const id = this.cameraDrag;
    this.cameraDrag = null;
    if (id) this.options.onCameraDrag?.(id, ...this.toWorld(e), true);
  };

  dispose(): void {
    window.removeEventListener("pointerup", this.onPointerUp);
    this.resizeObserver.disconnect();
    this.canvas.remove();
  }

  private toWorld(e: { clientX: number; clientY: number }): [number, number] {
    const r = this.canvas.getBoundingClientRect();
    return [
      this.center[0] + (e.clientX - r.left - this.canvas.clientWidth / 2) / this.scale,
      this.center[1] - (e.clientY - r.top - this.canvas.clientHeight / 2) / this.scale,
    ];
  }

  // The camera under the pointer (within a few pixels), if any.
  private cameraAt(e: { clientX: number; clientY: number }): string | null {
    const r = this.canvas.getBoundingClientRect();
    let best: string | null = null;
    let bestD = CAMERA_GRAB_PX;
    for (const c of this.data?.cameras ?? []) {
      if (!c.t_wc) continue;
      const [px, py] = this.toPx(c.t_wc[0], c.t_wc[1]);
      const d = Math.hypot(px - (e.clientX - r.left), py - (e.clientY - r.top));
      if (d <= bestD) {
        bestD = d;
        best = c.id;
      }
    }
    return best;
  }

  private toPx(x: number, y: number): [number, number] {
    const w = this.canvas.clientWidth;
    const h = this.canvas.clientHeight;
    return [w / 2 + (x - this.center[0]) * this.scale, h / 2 - (y - this.center[1]) * this.scale];
  }

  private draw(): void {
    const ctx = this.ctx;
    if (!ctx) return;
    const dpr = window.devicePixelRatio || 1;
    const w = this.canvas.clientWidth;
    const h = this.canvas.clientHeight;
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.fillStyle = "#0b1016";
    ctx.fillRect(0, 0, w, h);
    this.drawGrid(ctx, w, h);
    const d = this.data;
    if (!d) return;
    if (d.coverage) this.drawCoverage(ctx, d.coverage, h);

    for (const z of d.zones) {
      ctx.beginPath();
      if (z.type === "prism") {
        z.polygon.forEach(([x, y], i) => {
          const [px, py] = this.toPx(x, y);
          if (i === 0) ctx.moveTo(px, py);
          else ctx.lineTo(px, py);
        });
        ctx.closePath();
      } else {
        const [px, py] = this.toPx(z.center[0], z.center[1]);
        ctx.arc(px, py, z.radius * this.scale, 0, Math.PI * 2);
      }
      ctx.fillStyle = "rgba(255, 70, 70, 0.12)";
      ctx.fill();
      ctx.strokeStyle = "rgba(255, 90, 90, 0.8)";
      ctx.setLineDash([6, 4]);
      ctx.lineWidth = 1.5;
      ctx.stroke();
      ctx.setLineDash([]);
      const anchor = z.type === "prism" ? z.polygon[0] : [z.center[0], z.center[1] + z.radius];
      const [lx, ly] = this.toPx(anchor[0], anchor[1]);
      ctx.fillStyle = "rgba(255, 120, 120, 0.95)";
      ctx.font = "11px sans-serif";
      ctx.fillText(`${z.id} (${z.zMin}-${z.zMax} m)`, lx + 4, ly - 4);
    }

    const at: Record<string, [number, number]> = {};
    for (const c of d.cameras) {
      if (!c.t_wc || !c.R_wc) continue;
      const [px, py] = this.toPx(c.t_wc[0], c.t_wc[1]);
      at[c.id] = [Math.round(px), Math.round(py)];
      const ghost = d.ghosts?.includes(c.id) ?? false;
      ctx.setLineDash(ghost ? [3, 3] : []);
      const axis = opticalAxis(c.R_wc);
      const horiz = Math.hypot(axis[0], axis[1]);
      ctx.strokeStyle = "#7fc4ff";
      ctx.lineWidth = 2;
      if (horiz > 1e-3) {
        const len = 30 * horiz;
        ctx.beginPath();
        ctx.moveTo(px, py);
        ctx.lineTo(px + (axis[0] / horiz) * len, py - (axis[1] / horiz) * len);
        ctx.stroke();
      }
      ctx.fillStyle = ghost ? "rgba(255, 90, 90, 0.6)" : "#7fc4ff";
      ctx.beginPath();
      ctx.rect(px - 5, py - 5, 10, 10);
      ctx.fill();
      if (d.selectedCamera === c.id) {
        ctx.strokeStyle = "#ffffff";
        ctx.strokeRect(px - 8, py - 8, 16, 16);
        ctx.strokeStyle = "#7fc4ff";
      }
      if (axis[2] > 0.5) {
        // looking up: a ring marks the zenith-facing lens
        ctx.beginPath();
        ctx.arc(px, py, 9, 0, Math.PI * 2);
        ctx.stroke();
      }
      ctx.setLineDash([]);
      ctx.fillStyle = "#cfe8ff";
      ctx.font = "11px sans-serif";
      ctx.fillText(c.id, px + 10, py + 14);
    }
    // where each camera is drawn (CSS px on the canvas): the e2e test drags them
    if (this.options.onCameraDrag) this.canvas.dataset.cameras = JSON.stringify(at);

    for (const [id, trail] of d.trails) {
      if (trail.length < 2) continue;
      ctx.strokeStyle = trackColor(id, 55);
      ctx.globalAlpha = 0.7;
      ctx.lineWidth = 1.5;
      ctx.beginPath();
      trail.forEach((p, i) => {
        const [px, py] = this.toPx(p[0], p[1]);
        if (i === 0) ctx.moveTo(px, py);
        else ctx.lineTo(px, py);
      });
      ctx.stroke();
      ctx.globalAlpha = 1;
    }

    for (const t of d.tracks) {
      const [px, py] = this.toPx(t.position[0], t.position[1]);
      const color = trackColor(t.id);
      const e = planEllipse(t.covariance);
      if (e && e.a > 0) {
        ctx.beginPath();
        ctx.ellipse(px, py, Math.max(1, e.a * this.scale), Math.max(1, e.b * this.scale), -e.angle, 0, Math.PI * 2);
        ctx.fillStyle = color.replace("hsl", "hsla").replace(")", ", 0.15)");
        ctx.fill();
        ctx.strokeStyle = color;
        ctx.lineWidth = 1;
        ctx.stroke();
      }
      // velocity: where the track will be in 2 s (dashed, with a head)
      const vx = t.velocity[0] * 2 * this.scale;
      const vy = -t.velocity[1] * 2 * this.scale;
      const vlen = Math.hypot(vx, vy);
      if (vlen > 3) {
        ctx.strokeStyle = "rgba(235, 242, 250, 0.8)";
        ctx.lineWidth = 1.2;
        ctx.setLineDash([4, 3]);
        ctx.beginPath();
        ctx.moveTo(px, py);
        ctx.lineTo(px + vx, py + vy);
        ctx.stroke();
        ctx.setLineDash([]);
        const ux = vx / vlen;
        const uy = vy / vlen;
        const head = Math.min(7, vlen / 2);
        ctx.beginPath();
        ctx.moveTo(px + vx, py + vy);
        ctx.lineTo(px + vx - head * (ux - 0.5 * uy), py + vy - head * (uy + 0.5 * ux));
        ctx.lineTo(px + vx - head * (ux + 0.5 * uy), py + vy - head * (uy - 0.5 * ux));
        ctx.closePath();
        ctx.fillStyle = "rgba(235, 242, 250, 0.8)";
        ctx.fill();
      }
      const alerted = d.alertedTracks.has(t.id);
      // The marker's shape and outline say the class, its fill the track.
      classMarkerPath(ctx, t.class, px, py, d.selected === t.id ? 7 : 5);
      ctx.fillStyle = color;
      ctx.fill();
      ctx.strokeStyle = CLASS_STYLE[t.class].color;
      ctx.lineWidth = 1.5;
      ctx.stroke();
      if (alerted || d.selected === t.id) {
        ctx.strokeStyle = alerted ? "#ff4d4d" : "#ffffff";
        ctx.lineWidth = 2;
        ctx.beginPath();
        ctx.arc(px, py, 10, 0, Math.PI * 2);
        ctx.stroke();
      }
      ctx.fillStyle = "#ffffff";
      ctx.font = "bold 12px sans-serif";
      ctx.fillText(`T${t.id} ${classLabel(t)}  ${t.position[2].toFixed(0)} m`, px + 9, py - 8);
    }
  }

  // The slice as an n x n image stretched over its square (cells stay
  // sharp), and its colour bar with the median and blind fraction.
  private drawCoverage(ctx: CanvasRenderingContext2D, s: CoverageSlice, h: number): void {
    if (this.coverageCanvas?.slice !== s) {
      const canvas = document.createElement("canvas");
      canvas.width = s.n;
      canvas.height = s.n;
      const c = canvas.getContext("2d");
      if (!c) return;
      c.putImageData(new ImageData(coverageImage(s), s.n, s.n), 0, 0);
      this.coverageCanvas = { slice: s, canvas };
    }
    const side = s.n * s.step;
    const [x0, y0] = this.toPx(s.xMin, s.yMin + side);
    ctx.imageSmoothingEnabled = false;
    ctx.drawImage(this.coverageCanvas.canvas, x0, y0, side * this.scale, side * this.scale);
    ctx.imageSmoothingEnabled = true;
    const barW = 12;
    const barH = Math.min(160, h - 80);
    const bx = 10;
    const by = 30;
    for (let y = 0; y < barH; ++y) {
      const [r, g, b] = rampColor(1 - y / (barH - 1));
      ctx.fillStyle = `rgb(${r}, ${g}, ${b})`;
      ctx.fillRect(bx, by + y, barW, 1);
    }
    ctx.font = "10px sans-serif";
    ctx.fillStyle = "#cfe8ff";
    for (const v of [s.hi, Math.sqrt(s.lo * s.hi), s.lo]) {
      const y = by + (1 - logFraction(v, s.lo, s.hi)) * (barH - 1);
      ctx.fillText(`${v.toPrecision(2)} m`, bx + barW + 4, y + 3);
    }
    const median = s.median === null ? "" : `, median ${s.median.toPrecision(2)} m`;
    ctx.fillText(`error bound at ${s.altitude} m${median}, blind ${(100 * s.blindFraction).toFixed(0)} % (grey)`, bx, by - 8);
  }

  private drawGrid(ctx: CanvasRenderingContext2D, w: number, h: number): void {
    // grid step: a round number of metres, 40-150 px apart
    const raw = 80 / this.scale;
    const pow = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 5, 10].map((m) => m * pow).find((s) => s * this.scale >= 40) ?? pow * 10;
    const x0 = this.center[0] - w / 2 / this.scale;
    const x1 = this.center[0] + w / 2 / this.scale;
    const y0 = this.center[1] - h / 2 / this.scale;
    const y1 = this.center[1] + h / 2 / this.scale;
    ctx.strokeStyle = "#1b2633";
    ctx.lineWidth = 1;
    ctx.fillStyle = "#4a5b6e";
    ctx.font = "10px sans-serif";
    for (let x = Math.ceil(x0 / step) * step; x <= x1; x += step) {
      const [px] = this.toPx(x, 0);
      ctx.beginPath();
      ctx.moveTo(px, 0);
      ctx.lineTo(px, h);
      ctx.stroke();
      ctx.fillText(`${+x.toFixed(6)}`, px + 2, h - 4);
    }
    for (let y = Math.ceil(y0 / step) * step; y <= y1; y += step) {
      const [, py] = this.toPx(0, y);
      ctx.beginPath();
      ctx.moveTo(0, py);
      ctx.lineTo(w, py);
      ctx.stroke();
      ctx.fillText(`${+y.toFixed(6)}`, 2, py - 2);
    }
    const note = `grid ${step} m · x east, y north · wheel: zoom, drag: pan, double-click: fit`;
    const tw = ctx.measureText(note).width;
    ctx.fillStyle = "rgba(11, 16, 22, 0.85)";
    ctx.fillRect(w - tw - 14, 0, tw + 14, 18);
    ctx.fillStyle = "#6b7d91";
    ctx.fillText(note, w - tw - 7, 13);
  }
}
