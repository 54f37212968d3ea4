// Reconnect delays for the WebSocket: exponential with full jitter, capped.
export interface BackoffOptions {
  initialMs: number;
  maxMs: number;
  factor: number;
}

export const defaultBackoff: BackoffOptions = { initialMs: 500, maxMs: 15000, factor: 2 };

// Delay before attempt `attempt` (0 = the first retry). `random` in [0, 1):
// the delay is in [base/2, base] so clients that lost the server together do
// not all come back at the same instant.
export function backoffDelay(attempt: number, random: number, o: BackoffOptions = defaultBackoff): number {
  const base = Math.min(o.maxMs, o.initialMs * Math.pow(o.factor, Math.max(0, attempt)));
  return Math.round(base / 2 + (base / 2) * Math.min(Math.max(random, 0), 1));
}
