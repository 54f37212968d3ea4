// The live WebSocket: parses envelopes, reconnects with backoff, reports its
// state. Never throws into the page.
import { backoffDelay } from "./backoff";
import { parseEnvelope, type Envelope } from "./model";

export type StreamState =
  | { state: "idle" }
  | { state: "connecting"; attempt: number }
  | { state: "live"; since: number }
  | { state: "waiting"; attempt: number; retryAt: number; reason: string };

export class Stream {
  private ws: WebSocket | null = null;
  private attempt = 0;
  private timer: ReturnType<typeof setTimeout> | null = null;
  private stopped = true;
  private lastMessageAt = 0;
  private watchdog: ReturnType<typeof setInterval> | null = null;
  messages = 0;
  invalid = 0;

  constructor(
    private url: () => string,
    private onEnvelope: (e: Envelope) => void,
    private onState: (s: StreamState) => void,
    // The server pushes health every second: silence for this long means the
    // connection is dead even if the socket did not notice.
    private silenceMs = 10000,
  ) {}

  start(): void {
    this.stop();
    this.stopped = false;
    this.attempt = 0;
    this.open();
    this.watchdog = setInterval(() => {
      if (this.ws && this.ws.readyState === WebSocket.OPEN && Date.now() - this.lastMessageAt > this.silenceMs) {
        this.ws.close();
      }
    }, 1000);
  }

  stop(): void {
    this.stopped = true;
    if (this.timer) clearTimeout(this.timer);
    this.timer = null;
    if (this.watchdog) clearInterval(this.watchdog);
    this.watchdog = null;
    if (this.ws) {
      const ws = this.ws;
      this.ws = null;
      ws.onopen = ws.onclose = ws.onerror = ws.onmessage = null;
      try {
        ws.close();
      } catch {
        // already closed
      }
    }
    this.onState({ state: "idle" });
  }

  private open(): void {
    if (this.stopped) return;
    this.onState({ state: "connecting", attempt: this.attempt });
    let ws: WebSocket;
    try {
      ws = new WebSocket(this.url());
    } catch (e) {
      this.retry(e instanceof Error ? e.message : "cannot open");
      return;
    }
    this.ws = ws;
    ws.onopen = () => {
      this.attempt = 0;
      this.lastMessageAt = Date.now();
      this.onState({ state: "live", since: Date.now() });
    };
    ws.onmessage = (ev: MessageEvent) => {
      this.lastMessageAt = Date.now();
      if (typeof ev.data !== "string") return;
      ++this.messages;
      const env = parseEnvelope(ev.data);
      if (env.type === "invalid") ++this.invalid;
      try {
        this.onEnvelope(env);
      } catch (e) {
        // A view failing on one message must not kill the stream.
        console.warn("skywatch console: handling a message failed:", e);
      }
    };
    ws.onerror = () => {
      // followed by onclose, which schedules the retry
    };
    ws.onclose = (ev: CloseEvent) => {
      if (this.ws !== ws) return;
      this.ws = null;
      this.retry(ev.reason || `closed (${ev.code})`);
    };
  }

  private retry(reason: string): void {
    if (this.stopped) return;
    const delay = backoffDelay(this.attempt, Math.random());
    const attempt = ++this.attempt;
    this.onState({ state: "waiting", attempt, retryAt: Date.now() + delay, reason });
    this.timer = setTimeout(() => {
      this.timer = null;
      this.open();
    }, delay);
  }
}
