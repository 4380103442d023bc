// The lab's stations: driver, readiness, the attending operator and the trial they are
// asked about, the trials at the station, and the campaigns that wait for it and why.

import { api } from "./api.js";
import { duration, h, replace, table, when } from "./dom.js";

const POLL_MS = 3000;
const ASKS = { reset: "place the object, confirm the reset", score: "score the finished run" };

function trialLink(campaign, key) {
  return h("a", { href: `#/campaigns/${encodeURIComponent(campaign)}/trials/${encodeURIComponent(key)}`, class: "mono" }, key.slice(0, 12));
}

function asking(s) {
  if (!s.operator) return h("span", { class: "empty" }, "no operator attached");
  const a = s.asking;
  if (!a) return h("span", { class: "empty" }, "nothing: waiting for a trial");
  const what = ASKS[a.kind] || a.kind;
  if (a.hidden) return `${what} (a trial of a campaign you may not see)`;
  const since = a.asked_at ? ` · for ${duration(Date.now() / 1000 - a.asked_at)}` : "";
  return h("div", { class: "asking" }, h("strong", {}, what), h("br"), trialLink(a.campaign, a.key), ` · ${a.campaign}${since}`);
}

function waiting(s) {
  if (!s.waiting.length) return "–";
  return s.waiting.map((w) => h("div", { class: "wait" },
    h("a", { href: `#/campaigns/${encodeURIComponent(w.campaign)}` }, w.campaign), ": ", h("span", { class: "why" }, w.reason)));
}

export async function renderStations(root, _params, ctx) {
  const controller = new AbortController();
  const banner = h("div", {});
  const body = h("div", {}, h("p", { class: "empty" }, "loading…"));
  replace(root, h("h1", {}, "Stations"),
    h("p", { class: "status" }, "Physical robots that run station trials, with what their operator is asked now and the campaigns waiting for them."),
    banner, body);

  async function load() {
    try {
      const data = await api("/stations", { signal: controller.signal });
      replace(banner, data.error ? h("p", { class: "error" }, data.error) : null);
      const rows = data.stations.map((s) => {
        const options = Object.entries(s.options || {}).map(([k, v]) => `${k}=${v}`).join(" ");
        const running = (s.running || []).map((t) => h("div", {},
          trialLink(t.campaign, t.key), ` ${t.object} · ${t.campaign}${t.started_at ? ` · since ${when(t.started_at)}` : ""}`));
        return {
          attrs: { "data-station": s.station, "data-ready": s.ready ? "yes" : "no" },
          cells: [
            h("strong", {}, s.station),
            s.driver ? [s.driver, options ? h("div", { class: "options" }, options) : null] : "–",
            s.node || "–",
            [h("span", { class: s.ready ? "badge state-done" : "badge state-stopped" }, s.ready ? "ready" : "not ready"),
              s.ready ? null : h("div", { class: "why" }, s.error || s.reason || "")],
            s.operator || "none attached", asking(s),
            running.length ? running : "–", waiting(s), String(s.pending || 0),
          ],
        };
      });
      replace(body, table(["station", "driver", "node", "readiness", "operator", "operator is asked to", "trial running there",
        "campaigns waiting", "queued trials"], rows,
      { numeric: [8], id: "stations",
        empty: "No station agent runs and no campaign of yours waits for a station. A robot joins with `graspcamp worker start --head HOST:PORT --station NAME --driver ID`; its operator attends it with `graspcamp station attach NAME`." }));
    } catch (e) {
      if (!controller.signal.aborted) ctx.error(e);
    }
  }

  await load();
  const timer = setInterval(load, POLL_MS);
  return () => { clearInterval(timer); controller.abort(); };
}
