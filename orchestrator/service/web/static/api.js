// The JSON API of graspcamp serve, with the token kept in this tab's sessionStorage only.
// Every request carries it as "Authorization: Bearer"; a 401 anywhere signs the user out.

const TOKEN_KEY = "graspcamp.token";

export class ApiError extends Error {
  constructor(status, message) {
    super(message);
    this.status = status;
  }
}

export function token() {
  return sessionStorage.getItem(TOKEN_KEY);
}

export function setToken(value) {
  if (value) sessionStorage.setItem(TOKEN_KEY, value);
  else sessionStorage.removeItem(TOKEN_KEY);
}

function headers(extra = {}) {
  const t = token();
  return t ? { ...extra, Authorization: `Bearer ${t}` } : extra;
}

async function failure(res, { signingIn = false } = {}) {
  let message = `${res.status} ${res.statusText}`;
  try {
    const body = await res.json();
    if (body && body.detail) message = typeof body.detail === "string" ? body.detail : JSON.stringify(body.detail);
  } catch (_) { /* not JSON: keep the status line */ }
  if (res.status === 401 && !signingIn) window.dispatchEvent(new CustomEvent("graspcamp:unauthorized", { detail: message }));
  return new ApiError(res.status, message);
}

// Trial seeds are 64-bit integers: a JavaScript number would round them, so integers
// beyond 2^53 keep their exact digits as strings (where the browser gives the source).
export function parseJson(text) {
  return JSON.parse(text, (_key, value, context) =>
    (typeof value === "number" && !Number.isSafeInteger(value) && Number.isInteger(value) && context && context.source
      ? context.source : value));
}

// GET (or another method) a JSON route; throws ApiError with the server's own message.
// A 401 signs the user out, unless the request is the sign-in's own check of the token.
export async function api(path, { method = "GET", signal, signingIn = false } = {}) {
  const res = await fetch(path, { method, headers: headers({ Accept: "application/json" }), signal });
  if (!res.ok) throw await failure(res, { signingIn });
  return parseJson(await res.text());
}

// A route's body as an object URL (plots, downloads): links cannot carry the token.
export async function blobUrl(path, { method = "GET", signal } = {}) {
  const res = await fetch(path, { method, headers: headers(), signal });
  if (!res.ok) throw await failure(res);
  return URL.createObjectURL(await res.blob());
}

export async function download(path, filename) {
  const url = await blobUrl(path);
  const a = document.createElement("a");
  a.href = url;
  a.download = filename;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 60_000);
}

// Follow a server-sent-event route (EventSource cannot send a token, so fetch reads the
// stream). Calls onEvent(type, data) per event; reconnects after a dropped connection
// until the "end" event or signal aborts. Resolves when it stops.
export async function follow(path, onEvent, signal, { retryMs = 2000 } = {}) {
  while (!signal.aborted) {
    let ended = false;
    try {
      const res = await fetch(path, { headers: headers({ Accept: "text/event-stream" }), signal });
      if (!res.ok) throw await failure(res);
      const reader = res.body.pipeThrough(new TextDecoderStream()).getReader();
      let buffer = "";
      for (;;) {
        const { value, done } = await reader.read();
        if (done) break;
        buffer += value.replace(/\r\n/g, "\n");
        let cut;
        while ((cut = buffer.indexOf("\n\n")) >= 0) {
          const block = buffer.slice(0, cut);
          buffer = buffer.slice(cut + 2);
          let type = "message";
          const data = [];
          for (const line of block.split("\n")) {
            if (line.startsWith("event:")) type = line.slice(6).trim();
            else if (line.startsWith("data:")) data.push(line.slice(5).replace(/^ /, ""));
          }
          if (!data.length) continue;
          onEvent(type, parseJson(data.join("\n")));
          if (type === "end") ended = true;
        }
      }
    } catch (e) {
      if (signal.aborted) return;
      if (e instanceof ApiError && (e.status === 401 || e.status === 404)) throw e;
    }
    if (ended) return;
    await new Promise((resolve) => setTimeout(resolve, retryMs));
  }
}
