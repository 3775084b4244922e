// bary-comp tune: edits a W chain and shows the server's renders of it.
//
// The chain lives here as [{name, values}]; every change turns it into filtergraph text and asks
// the server for the visible views of the current frame. One request set is in flight at a
// time and only the latest change is rendered next, so dragging a slider never queues work.
// The server validates the chain: a bad value comes back as a 400 whose message is shown.
"use strict";

const $ = (id) => document.getElementById(id);
const state = { frames: [], chain: [], filters: {}, presets: [], prefix: "", canonical: "" };
let inflight = false, pending = false, renders = 0;

async function getJSON(url, options) {
  const response = await fetch(url, options);
  const data = await response.json().catch(() => ({ error: `HTTP ${response.status}` }));
  if (!response.ok) throw new Error(data.error || `HTTP ${response.status}`);
  return data;
}

function showError(message) {
  const box = $("error");
  box.textContent = message || "";
  box.hidden = !message;
  document.body.dataset.error = message ? "1" : "0";
}

// ---- chain text -------------------------------------------------------------------------

function valueText(param, value) {
  if (param.type === "bool") return value ? "true" : "false";
  if (param.type === "floats") return Array.isArray(value) ? value.join("/") : String(value).trim();
  return String(value).trim();
}

function chainText() {
  return state.chain.map((f) => {
    const decl = state.filters[f.name];
    const opts = decl.params.map((p) => `${p.name}=${valueText(p, f.values[p.name])}`);
    return opts.length ? `${f.name}=${opts.join(":")}` : f.name;
  }).join(",");
}

function commandFor(canonical) {
  return state.prefix + (canonical ? ` -w "${canonical}"` : "");
}

// ---- rendering --------------------------------------------------------------------------

function currentFrame() {
  return state.frames[Number($("frame").value)] ?? state.frames[0];
}

function visibleViews() {
  if ($("layout").value === "single") return [$("single-view").value];
  return ["w", "w_filtered", "composite"];
}

function renderURL(frame, text, view, full) {
  const q = new URLSearchParams({ frame: String(frame), chain: text, view, full: full ? "1" : "0" });
  return `/render?${q.toString()}`;
}

function scheduleRender() {
  pending = true;
  if (!inflight) pump();
}

async function pump() {
  pending = false;
  inflight = true;
  $("busy").hidden = false;
  document.body.dataset.busy = "1";
  const frame = currentFrame();
  const text = chainText();
  const views = visibleViews();
  try {
    const results = await Promise.all(views.map(async (view) => {
      const url = renderURL(frame, text, view, false);
      const response = await fetch(url);
      if (!response.ok) {
        const data = await response.json().catch(() => ({ error: `HTTP ${response.status}` }));
        throw new Error(data.error || `HTTP ${response.status}`);
      }
      return { view, url, chain: response.headers.get("X-Bary-Chain") || "", blob: await response.blob() };
    }));
    await Promise.all(results.map((r) => showImage(r)));
    state.canonical = results[0].chain;
    $("chain-text").textContent = state.canonical || "(no filters)";
    $("command").textContent = commandFor(state.canonical);
    $("full-link").href = renderURL(frame, text, views[views.length - 1], true);
    showError("");
    renders += 1;
    document.body.dataset.rendered = String(renders);
  } catch (err) {
    showError(err.message);
  }
  inflight = false;
  $("busy").hidden = true;
  document.body.dataset.busy = "0";
  if (pending) pump();
}

function showImage(result) {
  const img = $(`img-${result.view}`);
  const old = img.src;
  return new Promise((resolve) => {
    img.onload = img.onerror = () => {
      if (old.startsWith("blob:")) URL.revokeObjectURL(old);
      resolve();
    };
    img.dataset.url = result.url;
    img.dataset.chain = result.chain;
    img.src = URL.createObjectURL(result.blob);
  });
}

function applyLayout() {
  const single = $("layout").value === "single";
  $("single-view").hidden = !single;
  $("images").className = single ? "single" : "side";
  const shown = new Set(visibleViews());
  for (const fig of document.querySelectorAll("#images figure")) fig.hidden = !shown.has(fig.dataset.view);
}

// ---- controls ---------------------------------------------------------------------------

function sliderScale(param) {
  // Wide positive ranges (1e-6..1) get a logarithmic slider; huge ones (seeds) none at all.
  const [lo, hi] = param.range;
  if (param.type === "int" && hi - lo > 10000) return null;
  if (param.type === "float" && lo > 0 && hi / lo >= 1000) return { log: true, lo, hi, steps: 1000 };
  let step = 1;
  if (param.type === "float") step = Math.pow(10, Math.floor(Math.log10((hi - lo) / 1000)));
  return { log: false, lo, hi, step };
}

function toSlider(scale, value) {
  if (!scale.log) return value;
  return Math.round(Math.log(value / scale.lo) / Math.log(scale.hi / scale.lo) * scale.steps);
}

function fromSlider(scale, position, param) {
  if (scale.log) {
    const v = scale.lo * Math.pow(scale.hi / scale.lo, position / scale.steps);
    return Math.min(scale.hi, Math.max(scale.lo, Number(v.toPrecision(4))));
  }
  if (param.type === "int") return Math.round(position);
  const decimals = Math.max(0, -Math.round(Math.log10(scale.step)));
  return Number(Number(position).toFixed(decimals));
}

function numberControl(row, f, p) {
  const scale = sliderScale(p);
  const box = document.createElement("input");
  box.type = "text";
  box.inputMode = "decimal";
  box.value = String(f.values[p.name]);
  box.name = p.name;
  if (scale) {
    const slider = document.createElement("input");
    slider.type = "range";
    slider.name = p.name;
    slider.dataset.param = p.name;
    if (scale.log) { slider.min = "0"; slider.max = String(scale.steps); slider.step = "1"; }
    else { slider.min = String(scale.lo); slider.max = String(scale.hi); slider.step = String(scale.step); }
    slider.value = String(toSlider(scale, Number(f.values[p.name])));
    slider.title = `${p.range[0]} .. ${p.range[1]} ${p.unit}`.trim();
    slider.addEventListener("input", () => {
      const v = fromSlider(scale, Number(slider.value), p);
      f.values[p.name] = v;
      box.value = String(v);
      scheduleRender();
    });
    box.addEventListener("change", () => {
      const v = Number(box.value);
      f.values[p.name] = box.value.trim() !== "" && Number.isFinite(v) ? v : box.value;
      if (Number.isFinite(v)) slider.value = String(toSlider(scale, v));
      scheduleRender();
    });
    row.append(slider, box);
  } else {
    box.classList.add("wide");
    box.addEventListener("change", () => {
      const v = Number(box.value);
      f.values[p.name] = box.value.trim() !== "" && Number.isFinite(v) ? v : box.value;
      scheduleRender();
    });
    row.append(box);
  }
}

function paramRow(f, p) {
  const row = document.createElement("div");
  row.className = "param";
  const label = document.createElement("label");
  label.textContent = p.name;
  label.title = p.doc;
  row.append(label);
  if (p.choices) {
    const select = document.createElement("select");
    select.className = "wide";
    select.name = p.name;
    for (const c of p.choices) select.append(new Option(c, c, false, c === f.values[p.name]));
    select.addEventListener("change", () => { f.values[p.name] = select.value; scheduleRender(); });
    row.append(select);
  } else if (p.type === "bool") {
    const box = document.createElement("input");
    box.type = "checkbox";
    box.name = p.name;
    box.checked = Boolean(f.values[p.name]);
    box.addEventListener("change", () => { f.values[p.name] = box.checked; scheduleRender(); });
    row.append(box);
  } else if (p.type === "floats") {
    const box = document.createElement("input");
    box.type = "text";
    box.name = p.name;
    box.className = "wide";
    box.value = valueText(p, f.values[p.name]);
    box.title = `${p.length[0]}-${p.length[1]} numbers in ${p.range[0]}..${p.range[1]}, separated by /`;
    box.addEventListener("change", () => { f.values[p.name] = box.value; scheduleRender(); });
    row.append(box);
  } else if (p.type === "path") {
    const box = document.createElement("input");
    box.type = "text";
    box.name = p.name;
    box.className = "wide";
    box.value = f.values[p.name];
    box.title = "a file name (empty: none)";
    box.addEventListener("change", () => { f.values[p.name] = box.value.trim(); scheduleRender(); });
    row.append(box);
  } else {
    numberControl(row, f, p);
  }
  const unit = document.createElement("span");
  unit.className = "unit";
  unit.textContent = p.unit;
  row.append(unit);
  return row;
}

function moveFilter(i, delta) {
  const j = i + delta;
  if (j < 0 || j >= state.chain.length) return;
  [state.chain[i], state.chain[j]] = [state.chain[j], state.chain[i]];
  buildControls();
  scheduleRender();
}

function buildControls() {
  const host = $("chain");
  host.replaceChildren();
  if (!state.chain.length) {
    const empty = document.createElement("p");
    empty.className = "muted";
    empty.textContent = "No filters: W is used as rendered. Add a filter or apply a preset.";
    host.append(empty);
  }
  state.chain.forEach((f, i) => {
    const decl = state.filters[f.name];
    const box = document.createElement("div");
    box.className = "filter";
    box.dataset.index = String(i);
    box.dataset.filter = f.name;
    const head = document.createElement("div");
    head.className = "filter-head";
    const title = document.createElement("b");
    title.textContent = `${i + 1}. ${f.name}`;
    head.append(title);
    for (const [text, label, action] of [["\u2191", "move up", () => moveFilter(i, -1)],
                                         ["\u2193", "move down", () => moveFilter(i, 1)],
                                         ["\u2715", "remove", () => { state.chain.splice(i, 1); buildControls(); scheduleRender(); }]]) {
      const b = document.createElement("button");
      b.textContent = text;
      b.title = label;
      b.setAttribute("aria-label", `${label} ${f.name}`);
      b.addEventListener("click", action);
      head.append(b);
    }
    const summary = document.createElement("div");
    summary.className = "summary";
    summary.textContent = `${decl.summary} (${decl.colour_space})`;
    box.append(head, summary);
    for (const p of decl.params) box.append(paramRow(f, p));
    host.append(box);
  });
}

function defaults(name) {
  const values = {};
  for (const p of state.filters[name].params) values[p.name] = Array.isArray(p.default) ? [...p.default] : p.default;
  return { name, values };
}

async function applyPreset() {
  const name = $("preset").value;
  try {
    const data = await getJSON(`/api/parse?${new URLSearchParams({ chain: name })}`);
    state.chain = data.filters;
    buildControls();
    scheduleRender();
  } catch (err) {
    showError(err.message);
  }
}

async function save() {
  $("save-status").textContent = "saving...";
  try {
    const data = await getJSON("/api/save", {
      method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify({ chain: chainText() }),
    });
    $("save-status").textContent = `saved ${data.saved}`;
    document.body.dataset.saved = data.chain;
    $("chain-text").textContent = data.chain || "(no filters)";
    $("command").textContent = data.command;
    showError("");
  } catch (err) {
    $("save-status").textContent = "not saved";
    showError(err.message);
  }
}

async function init() {
  try {
    const [st, listing] = await Promise.all([getJSON("/api/state"), getJSON("/api/filters")]);
    state.frames = st.frames;
    state.chain = st.filters;
    state.prefix = st.command_prefix;
    state.canonical = st.chain;
    for (const f of listing.filters) state.filters[f.name] = f;
    $("inputs").textContent = `T0 ${st.inputs.T0} | T1 ${st.inputs.T1} | W ${st.inputs.W} | ${st.width}x${st.height}, blend ${st.blend_space} in ${st.working_space}`;
    const slider = $("frame");
    slider.max = String(Math.max(0, state.frames.length - 1));
    slider.value = String(Math.max(0, state.frames.indexOf(st.frame)));
    $("frame-label").textContent = String(currentFrame());
    slider.addEventListener("input", () => { $("frame-label").textContent = String(currentFrame()); scheduleRender(); });
    for (const f of listing.filters) $("add-filter").append(new Option(`${f.name}: ${f.summary}`, f.name));
    for (const p of listing.presets) $("preset").append(new Option(`${p.name}: ${p.chain}`, p.name));
    $("add").addEventListener("click", () => { state.chain.push(defaults($("add-filter").value)); buildControls(); scheduleRender(); });
    $("apply-preset").addEventListener("click", applyPreset);
    $("save").addEventListener("click", save);
    $("save").title = `write ${st.save_path}`;
    for (const id of ["layout", "single-view"]) $(id).addEventListener("change", () => { applyLayout(); scheduleRender(); });
    $("chain-text").textContent = st.chain || "(no filters)";
    $("command").textContent = st.command;
    buildControls();
    applyLayout();
    document.body.dataset.ready = "1";
    scheduleRender();
  } catch (err) {
    showError(`cannot start: ${err.message}`);
  }
}

init();
