// The lab's campaigns: the queue in start order, live progress, cancel and resume.

import { api, follow } from "./api.js";
import { badge, confirmButton, duration, h, num, progressBar, replace, table } from "./dom.js";

const POLL_MS = 2000;
const MAX_STREAMS = 4; // a browser opens ~6 connections per host; leave room for the rest
const RANK = { running: 0, queued: 1, stopped: 2, cancelled: 3, done: 4, imported: 5 };

export function sortCampaigns(campaigns) {
  return [...campaigns].sort((a, b) =>
    (RANK[a.state] ?? 9) - (RANK[b.state] ?? 9)
    || (a.state === "queued" ? (a.position ?? 1e9) - (b.position ?? 1e9) : 0)
    || (b.created_at || 0) - (a.created_at || 0));
}

// Why a campaign does not move, in words.
export function why(c, queue) {
  if (c.note) return c.note;
  if (c.state === "queued") {
    const where = c.position ? `position ${c.position} in the lab's queue` : "queued";
    return queue && queue.running >= queue.slots
      ? `${where}: waiting for a free slot (${queue.running} of ${queue.slots} running)`
      : `${where}: starting`;
  }
  if (c.state === "stopped") return c.service ? "stopped; resume to continue where it stopped" : "stopped; run locally: `graspcamp resume` continues it";
  if (c.state === "cancelled") return "cancelled; resume runs its unfinished trials";
  return "";
}

// Cancel and resume buttons for what the token may manage (it sees only those); a refusal
// (a campaign that ended meanwhile) is shown through onError.
export function actions(c, refresh, onError) {
  const out = [];
  if (!["done", "imported", "cancelled"].includes(c.state)) {
    out.push(confirmButton("Cancel", "Really cancel?", async () => {
      try {
        await api(`/campaigns/${encodeURIComponent(c.campaign)}/cancel`, { method: "POST" });
        await refresh();
      } catch (e) { onError(e); }
    }, { class: "danger", "data-action": "cancel", "data-campaign": c.campaign }));
  }
  if (c.service && ["stopped", "cancelled"].includes(c.state)) {
    const resume = h("button", { type: "button", "data-action": "resume", "data-campaign": c.campaign }, "Resume");
    resume.addEventListener("click", async () => {
      resume.disabled = true;
      try {
        await api(`/campaigns/${encodeURIComponent(c.campaign)}/resume`, { method: "POST" });
        await refresh();
      } catch (e) { onError(e); } finally { resume.disabled = false; }
    });
    out.push(resume);
  }
  return out;
}

export function rateText(live) {
  if (!live) return ["–", "–"];
  if (live.state !== "running") return ["–", "–"];
  return [live.rate > 0 ? `${num(live.rate, 1)}/s` : "–", duration(live.eta_s)];
}

export async function renderCampaigns(root, _params, ctx) {
  const controller = new AbortController();
  const streams = new Map(); // campaign -> AbortController
  const live = new Map(); // campaign -> latest SSE snapshot
  const body = h("div", {}, h("p", { class: "empty" }, "loading…"));
  const status = h("p", { class: "status", id: "campaigns-status" });
  replace(root, h("h1", {}, "Campaigns"), status, body);
  let latest = null;

  function draw() {
    if (!latest) return;
    const { campaigns, queue } = latest;
    status.textContent = `${campaigns.length} campaign${campaigns.length === 1 ? "" : "s"} visible to ${ctx.me.name}`
      + `${ctx.me.admin ? " (admin: every campaign)" : ""} · ${queue.running} of ${queue.slots} slot${queue.slots === 1 ? "" : "s"} running`;
    const rows = sortCampaigns(campaigns).map((c) => {
      const snap = { ...c, ...(live.get(c.campaign) || {}) };
      const [rate, eta] = rateText(live.get(c.campaign) && snap);
      return {
        attrs: { "data-campaign": c.campaign, "data-state": snap.state },
        cells: [
          c.state === "queued" && c.position ? `#${c.position}` : "",
          h("a", { href: `#/campaigns/${encodeURIComponent(c.campaign)}`, class: "name" }, c.campaign),
          badge(snap.state), c.owner || "–", String(c.priority),
          h("div", { class: "progress" }, progressBar(snap), h("span", { class: "count" }, `${snap.done} / ${snap.total}`)),
          rate, eta, snap.errored ? h("span", { class: "errors" }, String(snap.errored)) : "0",
          h("span", { class: "why" }, why(snap, queue)), h("span", { class: "actions" }, actions(c, load, ctx.error)),
        ],
      };
    });
    replace(body, table(["#", "campaign", "state", "owner", "priority", "progress", "trials/s", "ETA", "errored", "why", ""], rows,
      { numeric: [4, 6, 7, 8], id: "campaigns", empty: "No campaign yet. Submit one with `graspcamp submit SPEC.yaml --server URL`." }));
  }

  function stream(name) {
    const c = new AbortController();
    streams.set(name, c);
    follow(`/campaigns/${encodeURIComponent(name)}/events`, (type, data) => {
      live.set(name, data);
      draw();
      if (type === "end") load();
    }, c.signal).catch(() => {}).finally(() => streams.delete(name));
  }

  async function load() {
    try {
      const [list, queue] = await Promise.all([api("/campaigns", { signal: controller.signal }), api("/queue", { signal: controller.signal })]);
      latest = { campaigns: list.campaigns, queue };
      const running = new Set(list.campaigns.filter((c) => c.state === "running").map((c) => c.campaign));
      for (const [name, c] of streams) if (!running.has(name)) { c.abort(); streams.delete(name); }
      for (const name of running) if (!streams.has(name) && streams.size < MAX_STREAMS) stream(name);
      for (const name of live.keys()) if (!running.has(name)) live.delete(name);
      draw();
    } catch (e) {
      if (!controller.signal.aborted) ctx.error(e);
    }
  }

  await load();
  const timer = setInterval(load, POLL_MS);
  return () => {
    clearInterval(timer);
    controller.abort();
    for (const c of streams.values()) c.abort();
  };
}
