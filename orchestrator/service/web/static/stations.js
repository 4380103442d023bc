// The lab's stations: driver, readiness, the attending operator, the trials waiting there.

import { api } from "./api.js";
import { h, replace, table, when } from "./dom.js";

const POLL_MS = 3000;

export async function renderStations(root, _params, ctx) {
  const controller = new AbortController();
  const banner = h("div", {});
  const body = h("div", {}, h("p", { class: "empty" }, "loading…"));
  replace(root, h("h1", {}, "Stations"), banner, body);

  async function load() {
    try {
      const data = await api("/stations", { signal: controller.signal });
      replace(banner, data.error ? h("p", { class: "error" }, data.error) : null);
      const rows = data.stations.map((s) => {
        const options = Object.entries(s.options || {}).map(([k, v]) => `${k}=${v}`).join(" ");
        const running = (s.running || []).map((t) => h("div", {},
          h("a", { href: `#/campaigns/${encodeURIComponent(t.campaign)}/trials/${encodeURIComponent(t.key)}`, class: "mono" }, t.key.slice(0, 12)),
          ` ${t.object} · ${t.campaign}${t.started_at ? ` · since ${when(t.started_at)}` : ""}`));
        return {
          attrs: { "data-station": s.station },
          cells: [
            h("strong", {}, s.station), s.driver ? `${s.driver}${options ? ` (${options})` : ""}` : "–", s.node || "–",
            h("span", { class: s.ready ? "badge state-done" : "badge state-stopped" }, s.ready ? "ready" : "not ready"),
            s.ready ? "" : (s.error || s.reason || ""), s.operator || "none attached",
            running.length ? running : "–", String(s.pending || 0),
          ],
        };
      });
      replace(body, table(["station", "driver", "node", "readiness", "why not", "operator", "trial at the station", "trials queued for it"], rows,
        { numeric: [7], id: "stations",
          empty: "No station agent runs and no campaign of yours waits for a station. A robot joins with `graspcamp worker start --head HOST:PORT --station NAME --driver ID`; its operator attends it with `graspcamp station attach NAME`." }));
    } catch (e) {
      if (!controller.signal.aborted) ctx.error(e);
    }
  }

  await load();
  const timer = setInterval(load, POLL_MS);
  return () => { clearInterval(timer); controller.abort(); };
}
