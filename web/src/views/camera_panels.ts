// Live view per camera. The server streams no images yet: each panel shows
// the camera's fisheye image circle (dark), the 2D candidates the server
// sends in "candidates" envelopes (boxes; associated ones in their track's
// colour) and, as a dashed marker, where each live track projects through
// the camera's own lens model.
import { imageCircleRadius, projectWorld, type RigCamera } from "../geometry";
import type { CameraCandidates, Track } from "../model";
import { trackColor } from "./colors";

export class CameraPanels {
  private panels = new Map<string, { root: HTMLElement; canvas: HTMLCanvasElement; info: HTMLElement }>();
  private cameras: RigCamera[] = [];
  private candidates = new Map<string, { at: number; list: CameraCandidates }>();
  private tracks: Track[] = [];
  private showCandidates = true;

  constructor(private host: HTMLElement) {}

  setCameras(cameras: RigCamera[]): void {
    this.cameras = cameras;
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
      ctx.beginPath();
      ctx.arc(ccx, ccy, imageCircleRadius(cam) * s, 0, Math.PI * 2);
      ctx.fillStyle = "#111a24";
      ctx.fill();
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
          ctx.strokeStyle = c.track_id !== undefined ? trackColor(c.track_id) : "#ffd23f";
          ctx.lineWidth = 1.5;
          ctx.strokeRect(x - w / 2, y - h / 2, w, h);
        }
      }
      info.textContent = !this.showCandidates
        ? `playback · ${nTracks} tracks projected`
        : entry
        ? `${nCand} candidates · ${nTracks} tracks in view`
        : `no image or candidate stream · ${nTracks} tracks projected`;
    }
  }
}
