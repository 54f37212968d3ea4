// Health: per camera fps, drops and last frame age (table), a scaled-out
// site's edge nodes and the split's added latency, pipeline and per-camera
// fps over time, per-stage mean time over time (uPlot), warnings.
import uPlot from "uplot";
import "uplot/dist/uPlot.min.css";
import { c2OutputState, type Health } from "../model";
import { SeriesRing } from "../series";

const PALETTE = ["#7fc4ff", "#ffb347", "#9be37b", "#ff7a9c", "#c79bff", "#ffe066", "#5ee6d0", "#ff9f6b"];

class Chart {
  private plot: uPlot | null = null;
  private key = "";

  constructor(private host: HTMLElement, private title: string, private unit: string) {}

  set(names: string[], data: uPlot.AlignedData): void {
    const key = names.join("\u0001");
    const width = Math.max(200, this.host.clientWidth || 300);
    if (!this.plot || key !== this.key) {
      this.plot?.destroy();
      this.key = key;
      const opts: uPlot.Options = {
        title: this.title,
        width,
        height: 130,
        legend: { show: true, live: false },
        cursor: { show: false },
        scales: { x: { time: true }, y: { range: (_u, _min, max) => [0, Math.max(1, max * 1.15)] } },
        axes: [
          { stroke: "#8aa0b6", grid: { stroke: "#1b2633" }, ticks: { stroke: "#1b2633" } },
          { stroke: "#8aa0b6", grid: { stroke: "#1b2633" }, ticks: { stroke: "#1b2633" }, label: this.unit, size: 44 },
        ],
        series: [{}, ...names.map((n, i) => ({ label: n, stroke: PALETTE[i % PALETTE.length], width: 1.5, points: { show: false } }))],
      };
      this.host.replaceChildren();
      this.plot = new uPlot(opts, data, this.host);
    } else {
      if (Math.abs(this.plot.width - width) > 2) this.plot.setSize({ width, height: 130 });
      this.plot.setData(data);
    }
  }
}

export class HealthView {
  private fps = new SeriesRing(300);
  private stages = new SeriesRing(300);
  private fpsChart: Chart;
  private stageChart: Chart;

  constructor(
    private table: HTMLElement,
    private warnings: HTMLElement,
    fpsHost: HTMLElement,
    stageHost: HTMLElement,
  ) {
    this.fpsChart = new Chart(fpsHost, "frames per second", "fps");
    this.stageChart = new Chart(stageHost, "stage time (mean)", "ms");
  }

  update(h: Health, wallS: number): void {
    const fpsValues: Record<string, number> = { pipeline: h.fps };
    for (const c of h.cameras) fpsValues[c.id] = c.fps;
    this.fps.push(wallS, fpsValues);
    const stageValues: Record<string, number> = {};
    for (const s of h.stages) stageValues[s.stage] = s.mean_ms;
    this.stages.push(wallS, stageValues);
    this.fpsChart.set(...this.fps.aligned());
    if (h.stages.length > 0 || this.stages.names().length > 0) this.stageChart.set(...this.stages.aligned());
    this.renderTable(h);
  }

  private renderTable(h: Health): void {
    const rows = h.cameras.map((c) => {
      const age = Number.isFinite(c.last_frame_age_s) ? `${c.last_frame_age_s.toFixed(2)} s` : "–";
      const bad = c.state !== "ok" || c.last_frame_age_s > 1;
      return `<tr data-camera="${esc(c.id)}" class="${bad ? "bad" : ""}"><td>${esc(c.id)}</td><td>${esc(c.state)}</td><td>${c.fps.toFixed(1)}</td><td>${c.drops}</td><td>${age}</td></tr>`;
    });
    const stageRows = h.stages.map(
      (s) => `<tr><td colspan="2">${esc(s.stage)}</td><td>${s.mean_ms.toFixed(2)}</td><td colspan="2">${s.p99_ms.toFixed(2)}</td></tr>`,
    );
    const c2Rows = (h.c2 ?? []).map((o) => {
      const state = c2OutputState(o);
      const title = o.last_error ? ` title="${esc(o.last_error)}"` : "";
      return `<tr data-c2="${esc(o.kind)}-${esc(o.transport)}-${esc(o.address)}" class="${state.bad ? "bad" : ""}"${title}><td>${esc(o.kind)} ${esc(o.transport)} ${esc(o.address)}</td><td>${esc(state.text)}</td><td>${o.sent}</td><td>${o.lost}</td><td>${o.dropped_frames}</td></tr>`;
    });
    const nodeRows = (h.nodes ?? []).map((n) => {
      const bad = n.state !== "online";
      return `<tr data-node="${esc(n.id)}" class="${bad ? "bad" : ""}"><td>${esc(n.id)}</td><td>${esc(n.state)}</td><td>${n.clock_offset_ms.toFixed(1)}</td><td>${n.messages}</td><td>${n.rejected}</td><td>${esc(n.cameras.join(", "))}</td></tr>`;
    });
    const split = h.split_latency;
    const splitRow =
      split && split.sets > 0
        ? `<tr id="split-latency"><td colspan="6" title="the frame set's last candidate message published by its edge -> the set handed to fusion, over the recent sets">split adds p50 ${split.p50_ms.toFixed(2)} ms, p99 ${split.p99_ms.toFixed(2)} ms (${split.sets} sets)</td></tr>`
        : "";
    this.table.innerHTML =
      `<table class="grid"><thead><tr><th>camera</th><th>state</th><th>fps</th><th>drops</th><th>last frame</th></tr></thead><tbody>` +
      (rows.length ? rows.join("") : `<tr><td colspan="5" class="muted">no camera reports (engine: ${esc(h.engine)})</td></tr>`) +
      `</tbody></table>` +
      (stageRows.length
        ? `<table class="grid"><thead><tr><th colspan="2">stage</th><th>mean ms</th><th colspan="2">p99 ms</th></tr></thead><tbody>${stageRows.join("")}</tbody></table>`
        : "") +
      (nodeRows.length
        ? `<table class="grid" id="edge-nodes"><thead><tr><th>edge node</th><th>state</th><th title="its clock minus this node's">clock ms</th><th>messages</th><th>rejected</th><th>cameras</th></tr></thead><tbody>${nodeRows.join("")}${splitRow}</tbody></table>`
        : "") +
      (c2Rows.length
        ? `<table class="grid" id="c2-outputs"><thead><tr><th>C2 output</th><th>state</th><th>sent</th><th title="messages that could not be sent">lost</th><th title="frame sets dropped from a full queue">dropped</th></tr></thead><tbody>${c2Rows.join("")}</tbody></table>`
        : "");
    this.warnings.replaceChildren(
      ...h.warnings.map((w) => {
        const d = document.createElement("div");
        d.className = "warning";
        d.textContent = w;
        return d;
      }),
    );
  }
}

export function esc(s: string): string {
  return s.replace(/[&<>"']/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;" })[c] as string);
}
