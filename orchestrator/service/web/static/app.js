// The web view's shell: sign-in, navigation, and a hash router over the views.

import { api, setToken, token } from "./api.js";
import { renderCampaign } from "./campaign.js";
import { renderCampaigns } from "./campaigns.js";
import { h, replace } from "./dom.js";
import { renderStations } from "./stations.js";
import { renderTrial, renderTrials } from "./trials.js";

const ROUTES = [
  [/^\/?$/, () => ({ view: renderCampaigns, params: {} })],
  [/^\/campaigns$/, () => ({ view: renderCampaigns, params: {} })],
  [/^\/campaigns\/([^/]+)$/, (m) => ({ view: renderCampaign, params: { name: decodeURIComponent(m[1]) } })],
  [/^\/campaigns\/([^/]+)\/trials$/, (m, query) => ({ view: renderTrials, params: { name: decodeURIComponent(m[1]), query } })],
  [/^\/campaigns\/([^/]+)\/trials\/([^/]+)$/, (m) => ({ view: renderTrial, params: { name: decodeURIComponent(m[1]), key: decodeURIComponent(m[2]) } })],
  [/^\/stations$/, () => ({ view: renderStations, params: {} })],
];

const main = document.getElementById("view");
const who = document.getElementById("who");
const nav = document.getElementById("nav");
const flash = document.getElementById("flash");
let cleanup = () => {};
let me = null;
let generation = 0;

function showError(e) {
  replace(flash, h("p", { class: "error", role: "alert" }, e && e.message ? e.message : String(e)));
}

function signOut(message) {
  setToken(null);
  me = null;
  cleanup();
  cleanup = () => {};
  renderLogin(message);
}

window.addEventListener("graspcamp:unauthorized", (e) => signOut(`Signed out: ${e.detail}`));

function renderLogin(message) {
  nav.hidden = true;
  replace(who);
  replace(flash);
  const input = h("input", { type: "password", name: "token", id: "token", autocomplete: "off", placeholder: "gct_…", required: true, size: 52 });
  const error = h("p", { class: "error", id: "login-error", role: "alert", hidden: !message }, message || "");
  const form = h("form", { id: "login", class: "login" },
    h("h1", {}, "Sign in to graspcamp"),
    h("label", { for: "token" }, "API token"), input,
    h("button", { type: "submit", id: "sign-in" }, "Sign in"), error,
    h("p", { class: "hint" }, "An admin creates tokens on the head node with ", h("code", {}, "graspcamp token create NAME"),
      ". The token stays in this tab's session storage only: closing the tab forgets it."));
  form.addEventListener("submit", async (e) => {
    e.preventDefault();
    setToken(input.value.trim());
    try {
      me = await api("/me", { signingIn: true });
    } catch (err) {
      setToken(null);
      error.hidden = false;
      error.textContent = err.status === 401 ? "The server refused this token." : err.message;
      return;
    }
    route();
  });
  replace(main, form);
  input.focus();
}

async function route() {
  if (!token()) { renderLogin(); return; }
  const mine = ++generation;
  if (!me) {
    try { me = await api("/me"); } catch (_) { return; } // a 401 has signed out already
  }
  nav.hidden = false;
  replace(who, `${me.name}${me.admin ? " (admin)" : ""} `, h("button", { type: "button", id: "sign-out", onclick: () => signOut() }, "Sign out"));
  const [pathPart, queryPart] = (location.hash.replace(/^#/, "") || "/").split("?");
  const query = new URLSearchParams(queryPart || "");
  let found = null;
  for (const [re, make] of ROUTES) {
    const m = pathPart.match(re);
    if (m) { found = make(m, query); break; }
  }
  cleanup();
  cleanup = () => {};
  replace(flash);
  for (const a of nav.querySelectorAll("a")) a.classList.toggle("current", pathPart.startsWith(a.dataset.section) || (a.dataset.section === "/campaigns" && pathPart === "/"));
  if (!found) { replace(main, h("h1", {}, "Not found"), h("p", {}, h("a", { href: "#/campaigns" }, "Back to the campaigns"))); return; }
  main.dataset.view = found.view.name;
  try {
    const done = await found.view(main, found.params, { me, error: showError });
    if (mine !== generation) { done(); return; } // the user moved on while it loaded
    cleanup = done;
  } catch (e) {
    if (mine !== generation || !token()) return;
    replace(main, h("h1", {}, e.status === 404 ? "Not found" : "Error"), h("p", { class: "error", id: "view-error" }, e.message),
      h("p", {}, h("a", { href: "#/campaigns" }, "Back to the campaigns")));
  }
}

window.addEventListener("hashchange", route);
route();
