// REST client for /api/v1 with the bearer token. Never throws: every call
// resolves to a result the UI can show (network failures included).
export const API_BASE = "/api/v1";
export const TOKEN_KEY = "skywatch.token";

export type ApiResult<T> =
  | { ok: true; status: number; data: T; headers: Headers }
  | { ok: false; status: number; error: string };

export function loadToken(): string {
  try {
    return localStorage.getItem(TOKEN_KEY) ?? "";
  } catch {
    return "";
  }
}

export function saveToken(token: string): void {
  try {
    if (token) localStorage.setItem(TOKEN_KEY, token);
    else localStorage.removeItem(TOKEN_KEY);
  } catch {
    // storage disabled: the token lives for this page only
  }
}

export interface CameraImageResult {
  status: number; // 200 with an image; 204 none yet; 0 network failure
  tag: string; // the ETag: the same image when unchanged
  blob?: Blob;
  t?: number; // rig time of the image (X-Image-Time)
}

export class ApiClient {
  constructor(private token: () => string) {}

  // `signal` aborts the request (a newer one replaces it): it then resolves
  // as a network failure.
  async request<T = unknown>(method: string, path: string, body?: unknown, signal?: AbortSignal): Promise<ApiResult<T>> {
    const headers: Record<string, string> = { Accept: "application/json" };
    const token = this.token();
    if (token) headers.Authorization = `Bearer ${token}`;
    if (body !== undefined) headers["Content-Type"] = "application/json";
    let response: Response;
    try {
      response = await fetch(API_BASE + path, {
        method,
        headers,
        body: body === undefined ? undefined : JSON.stringify(body),
        cache: "no-store",
        signal,
      });
    } catch (e) {
      return { ok: false, status: 0, error: `network: ${e instanceof Error ? e.message : String(e)}` };
    }
    let text = "";
    try {
      text = await response.text();
    } catch {
      // body lost: handled below as unparsable
    }
    let data: unknown = undefined;
    if (text !== "") {
      try {
        data = JSON.parse(text);
      } catch {
        if (response.ok) return { ok: false, status: response.status, error: "response is not JSON" };
      }
    }
    if (!response.ok) {
      const msg =
        typeof data === "object" && data !== null && typeof (data as { error?: unknown }).error === "string"
          ? (data as { error: string }).error
          : response.statusText || "request failed";
      return { ok: false, status: response.status, error: `${response.status}: ${msg}` };
    }
    return { ok: true, status: response.status, data: data as T, headers: response.headers };
  }

  // GET /cameras/{id}/image: the camera's newest display JPEG. `cache:
  // "no-cache"` revalidates with the ETag, so an unchanged image costs a 304
  // (the browser hands back its cached copy with the same tag).
  async image(camera: string): Promise<CameraImageResult> {
    const token = this.token();
    if (!token) return { status: 401, tag: "" }; // logged out: the browser would log a 401
    const headers: Record<string, string> = { Authorization: `Bearer ${token}` };
    try {
      const response = await fetch(`${API_BASE}/cameras/${encodeURIComponent(camera)}/image`, {
        headers,
        cache: "no-cache",
      });
      if (response.status !== 200) return { status: response.status, tag: "" };
      const blob = await response.blob();
      const t = Number(response.headers.get("X-Image-Time"));
      return { status: 200, tag: response.headers.get("ETag") ?? "", blob, t: Number.isFinite(t) ? t : undefined };
    } catch {
      return { status: 0, tag: "" };
    }
  }

  get<T = unknown>(path: string): Promise<ApiResult<T>> {
    return this.request<T>("GET", path);
  }

  post<T = unknown>(path: string, body?: unknown): Promise<ApiResult<T>> {
    return this.request<T>("POST", path, body);
  }
}

// The WebSocket address of the stream. Browsers cannot set an Authorization
// header on a WebSocket: the server accepts `?access_token=` on this route
// only (server/http/api.h, Api::AuthorizeStream).
export function streamUrl(loc: { protocol: string; host: string }, token: string): string {
  const scheme = loc.protocol === "https:" ? "wss" : "ws";
  return `${scheme}://${loc.host}${API_BASE}/stream?access_token=${encodeURIComponent(token)}`;
}
