// A request asked for again and again (a plan recomputed while a camera is
// dragged): run `delayMs` after the last ask, but at least every `maxWaitMs`
// while asks keep coming, so the layer follows a long drag. At most one run
// is in flight: an ask that comes due meanwhile waits for it and then runs
// once with the newest state. The server computes a plan to its end even
// when the browser aborts the request (on one of its two HTTP threads), so
// aborting each older run during a drag would only pile work up there; an
// answer made obsolete (a new layout, another altitude) is aborted and never
// delivered: `restart`, `cancel`.
export interface Timers {
  setTimeout(fn: () => void, ms: number): unknown;
  clearTimeout(handle: unknown): void;
  now(): number;
}

const realTimers: Timers = {
  setTimeout: (fn, ms) => globalThis.setTimeout(fn, ms),
  clearTimeout: (h) => globalThis.clearTimeout(h as ReturnType<typeof setTimeout>),
  now: () => Date.now(),
};

export class DebouncedRequest<T> {
  private timer: unknown = null;
  private firstAsk: number | null = null; // when the waiting asks began
  private controller: AbortController | null = null; // the run in flight
  private queued = false; // a run is due once the one in flight ends
  private generation = 0;
  runs = 0; // runs started (for the page and the tests)
  aborted = 0; // runs aborted, their answers dropped

  constructor(
    private run: (signal: AbortSignal) => Promise<T>,
    private deliver: (value: T) => void,
    private delayMs = 120,
    private maxWaitMs = 400,
    private timers: Timers = realTimers,
  ) {}

  // Ask for a run (again), debounced: the newest state is what it reads.
  ask(): void {
    const now = this.timers.now();
    if (this.firstAsk === null) this.firstAsk = now;
    this.clearTimer(false);
    const wait = Math.max(0, Math.min(this.delayMs, this.firstAsk + this.maxWaitMs - now));
    this.timer = this.timers.setTimeout(() => this.due(), wait);
  }

  // A run now, or right after the one in flight (a camera let go, a field).
  flush(): void {
    this.clearTimer(true);
    this.due();
  }

  // The answer in flight is obsolete: abort it and run now.
  restart(): void {
    this.cancel();
    this.due();
  }

  // Forget the waiting asks and abort the run in flight: nothing is delivered.
  cancel(): void {
    this.clearTimer(true);
    this.queued = false;
    ++this.generation;
    if (this.controller) {
      this.controller.abort();
      ++this.aborted;
    }
    this.controller = null;
  }

  get busy(): boolean {
    return this.controller !== null || this.queued;
  }

  private clearTimer(resetWait: boolean): void {
    if (this.timer !== null) this.timers.clearTimeout(this.timer);
    this.timer = null;
    if (resetWait) this.firstAsk = null;
  }

  private due(): void {
    this.clearTimer(true);
    if (this.controller) this.queued = true;
    else void this.start();
  }

  private async start(): Promise<void> {
    const generation = this.generation;
    const controller = new AbortController();
    this.controller = controller;
    ++this.runs;
    let value: T | undefined;
    let ok = true;
    try {
      value = await this.run(controller.signal);
    } catch {
      ok = false;
    }
    if (generation !== this.generation) return; // cancelled meanwhile
    this.controller = null;
    const again = this.queued;
    this.queued = false;
    if (again) void this.start(); // before delivering: the page sees it busy
    if (ok) this.deliver(value as T);
  }
}
