// A request asked for again and again (a plan recomputed while a camera is
// dragged): run `delayMs` after the last ask, but at least every `maxWaitMs`
// while asks keep coming, so the layer follows a long drag; starting a run
// aborts the one in flight, and only the newest run's answer is delivered.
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
  private firstAsk: number | null = null; // when the pending asks began
  private controller: AbortController | null = null;
  private generation = 0;
  runs = 0; // runs started (for the page and the tests)
  aborted = 0; // runs aborted by a newer one

  constructor(
    private run: (signal: AbortSignal) => Promise<T>,
    private deliver: (value: T) => void,
    private delayMs = 120,
    private maxWaitMs = 400,
    private timers: Timers = realTimers,
  ) {}

  // Ask for a run (again): the newest state is what the run reads.
  ask(): void {
    const now = this.timers.now();
    if (this.firstAsk === null) this.firstAsk = now;
    if (this.timer !== null) this.timers.clearTimeout(this.timer);
    const wait = Math.max(0, Math.min(this.delayMs, this.firstAsk + this.maxWaitMs - now));
    this.timer = this.timers.setTimeout(() => void this.fire(), wait);
  }

  // Run now (no debounce), e.g. when the operator lets go of the camera.
  flush(): Promise<void> {
    return this.fire();
  }

  // Forget pending asks and abort the run in flight: nothing is delivered.
  cancel(): void {
    if (this.timer !== null) this.timers.clearTimeout(this.timer);
    this.timer = null;
    this.firstAsk = null;
    ++this.generation;
    if (this.controller) {
      this.controller.abort();
      ++this.aborted;
    }
    this.controller = null;
  }

  get busy(): boolean {
    return this.controller !== null;
  }

  private async fire(): Promise<void> {
    this.cancel();
    const generation = this.generation;
    const controller = new AbortController();
    this.controller = controller;
    ++this.runs;
    let value: T;
    try {
      value = await this.run(controller.signal);
    } catch {
      if (generation === this.generation) this.controller = null;
      return;
    }
    if (generation !== this.generation) return; // a newer run started
    this.controller = null;
    this.deliver(value);
  }
}
