// A ring of time samples of named values whose set may change over time
// (cameras appearing), turned into uPlot's aligned arrays (null where a
// series had no value at that time).
export class SeriesRing {
  private times: number[] = [];
  private rows: Record<string, number>[] = [];
  private order: string[] = [];

  constructor(private capacity: number) {}

  push(t: number, values: Record<string, number>): void {
    if (this.times.length > 0 && t < this.times[this.times.length - 1]) {
      // clock went backwards: start over rather than draw a zig-zag
      this.times = [];
      this.rows = [];
    }
    this.times.push(t);
    this.rows.push({ ...values });
    for (const k of Object.keys(values)) if (!this.order.includes(k)) this.order.push(k);
    while (this.times.length > this.capacity) {
      this.times.shift();
      this.rows.shift();
    }
    // forget series with no sample left
    this.order = this.order.filter((k) => this.rows.some((r) => k in r));
  }

  names(): string[] {
    return [...this.order];
  }

  get length(): number {
    return this.times.length;
  }

  aligned(): [string[], [number[], ...(number | null)[][]]] {
    const names = this.names();
    const cols = names.map((k) => this.rows.map((r) => (k in r && Number.isFinite(r[k]) ? r[k] : null)));
    return [names, [this.times.slice(), ...cols]];
  }
}
