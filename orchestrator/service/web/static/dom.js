// DOM building with createElement only (never HTML strings): every API value is a text node.

export function h(tag, attrs = {}, ...children) {
  const el = document.createElement(tag);
  for (const [key, value] of Object.entries(attrs || {})) {
    if (value === null || value === undefined || value === false) continue;
    if (key.startsWith("on") && typeof value === "function") el.addEventListener(key.slice(2), value);
    else if (key === "class") el.className = value;
    else if (key === "dataset") Object.assign(el.dataset, value);
    else el.setAttribute(key, value === true ? "" : String(value));
  }
  append(el, children);
  return el;
}

function append(el, children) {
  for (const child of children.flat(Infinity)) {
    if (child === null || child === undefined || child === false) continue;
    el.append(child instanceof Node ? child : document.createTextNode(String(child)));
  }
}

export function replace(el, ...children) {
  el.replaceChildren();
  append(el, children);
  return el;
}

export function pct(x, digits = 1) {
  return x === null || x === undefined ? "–" : `${(100 * x).toFixed(digits)}%`;
}

export function num(x, digits = 2) {
  if (x === null || x === undefined || Number.isNaN(x)) return "–";
  if (Math.abs(x) >= 1000) return Math.round(x).toLocaleString("en");
  return Number(x).toFixed(digits);
}

export function pvalue(p) {
  if (p === null || p === undefined) return "–";
  return p < 1e-4 ? "<0.0001" : p.toFixed(4);
}

export function duration(s) {
  if (s === null || s === undefined || !Number.isFinite(s)) return "–";
  s = Math.max(0, Math.round(s));
  if (s < 60) return `${s} s`;
  if (s < 3600) return `${Math.floor(s / 60)} min ${s % 60} s`;
  return `${Math.floor(s / 3600)} h ${Math.floor((s % 3600) / 60)} min`;
}

export function when(epochS) {
  if (!epochS) return "–";
  const d = new Date(epochS * 1000);
  return d.toLocaleString("en-GB", { dateStyle: "short", timeStyle: "medium" });
}

export function badge(state) {
  return h("span", { class: `badge state-${state}` }, state);
}

export function table(headers, rows, { numeric = [], empty = "nothing to show", id } = {}) {
  const numericSet = new Set(numeric);
  if (!rows.length) return h("p", { class: "empty", id }, empty);
  return h("div", { class: "scroll" },
    h("table", { id },
      h("thead", {}, h("tr", {}, headers.map((name, i) => h("th", { class: numericSet.has(i) ? "num" : null }, name)))),
      h("tbody", {}, rows.map((row) => {
        const cells = Array.isArray(row) ? row : row.cells;
        return h("tr", row.attrs || {}, cells.map((v, i) => h("td", { class: numericSet.has(i) ? "num" : null }, v)));
      }))));
}

// A progress bar of done / errored / cancelled / running shares of total.
export function progressBar(c) {
  const total = Math.max(1, c.total || 0);
  // Widths through the CSSOM: the Content-Security-Policy refuses inline style attributes.
  const part = (n, cls, label) => {
    if (!(n > 0)) return null;
    const seg = h("span", { class: `seg ${cls}`, title: `${n} ${label}` });
    seg.style.width = `${(100 * n) / total}%`;
    return seg;
  };
  return h("div", { class: "bar", role: "progressbar", "aria-valuemin": 0, "aria-valuemax": c.total || 0, "aria-valuenow": c.done || 0 },
    part(c.done, "done", "done"), part(c.errored, "errored", "errored"),
    part(c.cancelled, "cancelled", "cancelled"), part(c.running, "running", "running"));
}

// A button that asks once more before acting (no modal dialog to dismiss).
export function confirmButton(label, confirmLabel, action, attrs = {}) {
  let armed = null;
  const button = h("button", { type: "button", ...attrs }, label);
  button.addEventListener("click", async () => {
    if (!armed) {
      button.textContent = confirmLabel;
      button.classList.add("armed");
      armed = setTimeout(() => { armed = null; button.textContent = label; button.classList.remove("armed"); }, 5000);
      return;
    }
    clearTimeout(armed);
    armed = null;
    button.disabled = true;
    try { await action(); } finally { button.disabled = false; button.textContent = label; button.classList.remove("armed"); }
  });
  return button;
}

// Calls fn at most once per `ms`, the last call always running (trailing edge).
export function throttle(fn, ms) {
  let last = 0;
  let timer = null;
  return (...args) => {
    const wait = last + ms - Date.now();
    if (timer) clearTimeout(timer);
    if (wait <= 0) { last = Date.now(); fn(...args); return; }
    timer = setTimeout(() => { last = Date.now(); timer = null; fn(...args); }, wait);
  };
}
