// Live view per camera: the camera's newest image (GET /cameras/{id}/image,
// a downscaled JPEG the engine makes a few times a second; polled while
// live, revalidated by ETag) or, without one, the fisheye image circle
// (dark); on it the 2D candidates of the "candidates" stream messages (boxes:
// in their track's colour with its id when association assigned them to a
// confirmed track, cyan when triangulated into a point without a track,
// yellow when unassociated) and, as a dashed marker, where each live track
// projects through the camera's own lens model.
import type { CameraImageResult } from "../api";
import { imageCircleRadius, projectWorld, type RigCamera } from "../geometry";
import type { CameraCandidates, Track } from "../model";
import { trackColor } from "./colors";

export type ImageLoader = (camera: string) => Promise<CameraImageResult>;

export const IMAGE_POLL_MS = 500;

interface CameraImage {
  bitmap: ImageBitmap;
  tag: string;
  t?: number;
}

export class CameraPanels {
  private panels = new Map<string, { root: HTMLElement; canvas: HTMLCanvasElement; info: HTMLElement }>();
  private cameras: RigCamera[] = [];
  private candidates = new Map<string, { at: number; list: CameraCandidates }>();
  private tracks: Track[] = [];
  private showCandidates = true;
  private images = new Map<string, CameraImage>();
  private loading = new Set<string>();
  private poll: ReturnType<typeof setInterval> | undefined;

  constructor(
    private host: HTMLElement,
    private loadImage?: ImageLoader,
  ) {}

  setCameras(cameras: RigCamera[]): void {
    this.cameras = cameras;
    this.images.clear();
    if (this.poll !== undefined) clearInterval(this.poll);
    this.poll = undefined;
    if (this.loadImage && cameras.length > 0) {
      this.poll = setInterval(() => this.pollImages(), IMAGE_POLL_MS);
      this.pollImages();
    }
    this.host.replaceChildren();
    this.panels.clear();
    if (cameras.length === 0) {
      const empty = document.createElement("div");
      empty.className = "muted pad";
      empty.textContent = "No camera layout yet (GET /api/v1/rig).";
      this.host.appendChild(empty);
      return;
    }
    for (const cam of cameras) {
      const root = document.createElement("div");
      root.className = "cam-panel";
      root.dataset.camera = cam.id;
      const title = document.createElement("div");
      title.className = "cam-title";
      title.textContent = `${cam.id} · ${cam.model} ${cam.width}x${cam.height}${cam.fov_deg ? ` · ${cam.fov_deg}°` : ""}`;
      const canvas = document.createElement("canvas");
      const info = document.createElement("div");
      info.className = "cam-info muted";
      root.append(title, canvas, info);
      this.host.appendChild(root);
      this.panels.set(cam.id, { root, canvas, info });
    }
    this.draw();
  }

  setCandidates(list: CameraCandidates[]): void {
    const now = Date.now();
    for (const c of list) this.candidates.set(c.camera, { at: now, list: c });
    this.draw();
  }

  // `live` false (history playback): the live candidates do not belong to
  // the tracks shown, so only the projected tracks are drawn.
  setTracks(tracks: Track[], live = true): void {
    this.tracks = tracks;
    this.showCandidates = live;
    this.draw();
  }

  // One request in flight per camera; a new tag is decoded and drawn.
  private pollImages(): void {
    if (!this.loadImage || !this.showCandidates || document.hidden) return;
    for (const cam of this.cameras) {
      if (this.loading.has(cam.id)) continue;
      this.loading.add(cam.id);
      void this.loadImage(cam.id)
        .then(async (r) => {
          if (r.status !== 200 || !r.blob || r.tag === this.images.get(cam.id)?.tag) return;
          const bitmap = await createImageBitmap(r.blob);
          this.images.get(cam.id)?.bitmap.close();
          this.images.set(cam.id, { bitmap, tag: r.tag, t: r.t });
          this.draw();
        })
        .catch(() => {
          // an undecodable image: keep the previous one
        })
        .finally(() => this.loading.delete(cam.id));
    }
  }

  draw(): void {
    const now = Date.now();
    for (const cam of this.cameras) {
      const panel = this.panels.get(cam.id);
      if (!panel) continue;
      const { canvas, info } = panel;
      const size = Math.max(60, Math.floor(canvas.clientWidth || 160));
      const dpr = window.devicePixelRatio || 1;
      if (canvas.width !== Math.round(size * dpr)) {
        canvas.width = Math.round(size * dpr);
        canvas.height = Math.round(size * dpr);
      }
      const ctx = canvas.getContext("2d");
      if (!ctx) continue;
      ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
      ctx.fillStyle = "#05070a";
      ctx.fillRect(0, 0, size, size);
      // image -> panel: fit the whole image
      const s = size / Math.max(cam.width, cam.height);
      const ox = (size - cam.width * s) / 2;
      const oy = (size - cam.height * s) / 2;
      const px = (x: number, y: number): [number, number] => [ox + (x + 0.5) * s, oy + (y + 0.5) * s];
      ctx.strokeStyle = "#1d2a38";
      ctx.strokeRect(ox, oy, cam.width * s, cam.height * s);
      const [ccx, ccy] = px(cam.cx, cam.cy);
      // The live image belongs to the live candidates, not to playback.
      const image = this.showCandidates ? this.images.get(cam.id) : undefined;
      if (image) {
        ctx.drawImage(image.bitmap, ox, oy, cam.width * s, cam.height * s);
        panel.root.dataset.imageT = image.t === undefined ? "" : image.t.toFixed(2);
      } else {
        delete panel.root.dataset.imageT;
      }
      ctx.beginPath();
      ctx.arc(ccx, ccy, imageCircleRadius(cam) * s, 0, Math.PI * 2);
      if (!image) {
        ctx.fillStyle = "#111a24";
        ctx.fill();
      }
      ctx.strokeStyle = "#2d4258";
      ctx.stroke();

      let nTracks = 0;
      for (const t of this.tracks) {
        const uv = projectWorld(cam, t.position);
        if (!uv || uv[0] < -0.5 || uv[1] < -0.5 || uv[0] >= cam.width - 0.5 || uv[1] >= cam.height - 0.5) continue;
        ++nTracks;
        const [x, y] = px(uv[0], uv[1]);
        ctx.strokeStyle = trackColor(t.id);
        ctx.setLineDash([3, 2]);
        ctx.lineWidth = 1.2;
        ctx.beginPath();
        ctx.moveTo(x, y - 6);
        ctx.lineTo(x + 6, y);
        ctx.lineTo(x, y + 6);
        ctx.lineTo(x - 6, y);
        ctx.closePath();
        ctx.stroke();
        ctx.setLineDash([]);
        ctx.fillStyle = trackColor(t.id, 75);
        ctx.font = "10px sans-serif";
        ctx.fillText(`T${t.id}`, x + 7, y - 5);
      }

      const entry = this.candidates.get(cam.id);
      let nCand = 0;
      if (entry && this.showCandidates && now - entry.at < 2000) {
        for (const c of entry.list.candidates) {
          ++nCand;
          const [x, y] = px(c.x, c.y);
          const w = Math.max(5, (c.w ?? 0) * s);
          const h = Math.max(5, (c.h ?? 0) * s);
          const color = c.track_id !== undefined ? trackColor(c.track_id) : c.point !== undefined ? "#5ce1e6" : "#ffd23f";
          ctx.strokeStyle = color;
          ctx.lineWidth = 1.5;
          ctx.strokeRect(x - w / 2, y - h / 2, w, h);
          if (c.track_id !== undefined) {
            ctx.fillStyle = color;
            ctx.font = "10px sans-serif";
            ctx.fillText(`${c.track_id}`, x + w / 2 + 2, y + h / 2 + 8);
          }
        }
      }
      const what = entry ? `${nCand} candidates · ${nTracks} tracks in view` : `no candidate stream · ${nTracks} tracks projected`;
      info.textContent = !this.showCandidates
        ? `playback · ${nTracks} tracks projected`
        : image
        ? `${what} · image t ${image.t === undefined ? "?" : image.t.toFixed(1)} s`
        : `no image · ${what}`;
    }
  }
}
