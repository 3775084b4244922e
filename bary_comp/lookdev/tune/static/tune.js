// bary-comp tune: edits W chains and shows the server's renders of them, still or in playback.
//
// Two looks live here, A and B: a chain ([{name, values}]) per weight (one, W, for T0, T1 and W;
// one per light for several lights) and a ramp's knots; the controls edit one of them. Paused,
// every change turns the chains into filtergraph text and asks the server for the visible
// views of the current frame: a proxy first where the preview is smaller than the frame (the
// chain run on downscaled inputs, fast), then the exact view. One request set is in flight at
// a time and only the latest change is rendered next, so dragging a slider never queues work.
// Playing, a clock moves the playhead at the sequence's fps; frames ahead of it are fetched in
// the background into a small cache (a few frames, whatever the sequence's length), and a
// frame not ready when its time comes is dropped, never waited for. The server validates the
// chains: a bad value comes back as a 400 whose message is shown.
"use strict";

const $ = (id) => document.getElementById(id);
const SIDES = ["A", "B"];
const state = {
  frames: [], chains: { A: [[]], B: [[]] }, edit: "A", filters: {}, presets: [],
  weights: [{ label: "W", light: null }], weight: 0, viewLight: 0, ramp: null, knots: { A: null, B: null },
  canonical: { A: "", B: "" }, fps: 24, frameWidth: 0, width: 0, inIndex: 0, outIndex: 0, split: 0.5,
  inputAt: null,
};
let inflight = false, pending = false, renders = 0, paints = 0;
// Input-to-paint times (ms) of the latest changes: the first picture (a proxy or the exact
// view) and the exact one; ``fetched``: input to the first picture's bytes received (the rest
// of ``first`` is the browser decoding and painting them). Read by the latency benchmark;
// bounded.
const latency = { first: [], exact: [], fetched: [], proxies: 0 };
window.tunerLatency = latency;
const LATENCY_KEEP = 500;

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

// The chain the controls add filters and presets to: that of the edited side's chosen weight.
function edited() {
  return state.chains[state.edit][state.weight];
}

function several() {
  return state.weights.length > 1;
}

// ---- chain text -------------------------------------------------------------------------

function valueText(param, value) {
  if (param.type === "bool") return value ? "true" : "false";
  if (param.type === "floats") return Array.isArray(value) ? value.join("/") : String(value).trim();
  return String(value).trim();
}

function chainOf(list) {
  return list.map((f) => {
    const decl = state.filters[f.name];
    const opts = decl.params.map((p) => `${p.name}=${valueText(p, f.values[p.name])}`);
    return opts.length ? `${f.name}=${opts.join(":")}` : f.name;
  }).join(",");
}

// The chain Save writes: the edited side's chain of the chosen weight.
function chainText(side) {
  return chainOf(state.chains[side][state.weight]);
}

// The query of a side's look: W's chain, or one chain per weight; and a ramp's knots.
function lookQuery(side, q) {
  if (several()) q.set("chains", JSON.stringify(state.chains[side].map(chainOf)));
  else q.set("chain", chainOf(state.chains[side][0]));
  if (state.ramp) q.set("knots", state.knots[side].join(","));
}

// The render command of the edited side's whole look, as the server prints it (every light's
// chain, a ramp's knots); a later look's answer wins over an earlier one still on its way.
let commandAsked = 0;
async function showCommand() {
  const asked = ++commandAsked;
  const q = new URLSearchParams();
  lookQuery(state.edit, q);
  try {
    const data = await getJSON(`/api/command?${q}`);
    if (asked !== commandAsked) return;
    $("command").textContent = data.command;
    document.body.dataset.commandLook = data.look;
  } catch (err) {
    if (asked === commandAsked) $("command").textContent = `(no command: ${err.message})`;
  }
}

function showChain() {
  const text = state.canonical[state.edit];
  $("chain-text").textContent = text || "(no filters)";
  showCommand();
  $("caption-a").textContent = state.canonical.A || "(no filters)";
  $("caption-b").textContent = state.canonical.B || "(no filters)";
}

// ---- frames -----------------------------------------------------------------------------

function currentIndex() {
  return Number($("frame").value);
}

function currentFrame() {
  return state.frames[currentIndex()] ?? state.frames[0];
}

function setIndex(index) {
  const clamped = Math.max(0, Math.min(state.frames.length - 1, index));
  $("frame").value = String(clamped);
  $("frame-label").textContent = String(state.frames[clamped]);
  document.body.dataset.frame = String(state.frames[clamped]);
}

function showRange() {
  const whole = state.inIndex === 0 && state.outIndex === state.frames.length - 1;
  $("range-label").textContent = whole ? "" : `in ${state.frames[state.inIndex]} out ${state.frames[state.outIndex]}`;
  document.body.dataset.range = `${state.frames[state.inIndex]}-${state.frames[state.outIndex]}`;
}

function markIn() {
  state.inIndex = currentIndex();
  if (state.outIndex < state.inIndex) state.outIndex = state.inIndex;
  showRange();
}

function markOut() {
  state.outIndex = currentIndex();
  if (state.inIndex > state.outIndex) state.inIndex = state.outIndex;
  showRange();
}

function step(delta) {
  pause();
  setIndex(currentIndex() + delta);
  scheduleRender();
}

function jump(index) {
  pause();
  setIndex(index);
  scheduleRender();
}

// ---- what is shown ----------------------------------------------------------------------

function comparing() {
  return $("compare").value !== "off";
}

function visibleViews() {
  if ($("layout").value === "single") return [$("single-view").value];
  return ["w", "w_filtered", "composite"];
}

// The images on screen: the side whose chain each shows, the view and the <img>.
function slots() {
  if (comparing()) {
    const view = $("single-view").value;
    return SIDES.map((side) => ({ side, view, img: $(`img-${side.toLowerCase()}`) }));
  }
  return visibleViews().map((view) => ({ side: "A", view, img: $(`img-${view}`) }));
}

function proxyHelps() {
  return state.width !== "full" && state.width < state.frameWidth;
}

// T0, T1 and W as read do not depend on the chain: their URL names none, so a change of the
// chain finds the one on screen already and fetches nothing.
const PLAIN = new Set(["t0", "t1", "w"]);
// With several lights, T1, W and W as blended are those of the light the Light menu picks.
const LIGHT_VIEWS = new Set(["t1", "w", "w_filtered"]);

// A proxy comes as JPEG (encoded and decoded in a fraction of a PNG's time, and shown only until
// the exact view replaces it, or for a frame of playback); the exact view as PNG.
function renderURL(frame, side, view, { full = false, proxy = false } = {}) {
  const plain = PLAIN.has(view);
  const q = new URLSearchParams({ frame: String(frame), view });
  if (plain) q.set("chain", "");
  else lookQuery(side, q);
  if (several() && LIGHT_VIEWS.has(view)) q.set("light", state.weights[state.viewLight].light);
  if (full || state.width === "full") q.set("full", "1");
  else q.set("width", String(state.width));
  if (proxy && !plain) { q.set("proxy", "1"); q.set("format", "jpeg"); }
  return `/render?${q.toString()}`;
}

// The image on screen when it is the one ``url`` names, or the exact view of what a proxy URL
// asks for (the side of an A/B comparison that did not change keeps its exact view); otherwise
// it is fetched.
function fetchUnlessShown(img, url, exactURL = url) {
  const shown = img.dataset.url;
  if ((shown === url || shown === exactURL) && img.complete && img.naturalWidth > 0) {
    return Promise.resolve({ url: shown, chain: img.dataset.chain, proxy: img.dataset.proxy === "1", painted: true });
  }
  return fetchImage(url);
}

async function fetchImage(url) {
  const response = await fetch(url);
  if (!response.ok) {
    const data = await response.json().catch(() => ({ error: `HTTP ${response.status}` }));
    throw new Error(data.error || `HTTP ${response.status}`);
  }
  return {
    url, chain: response.headers.get("X-Bary-Look") || response.headers.get("X-Bary-Chain") || "",
    proxy: response.headers.get("X-Bary-Proxy") === "1",
    blob: await response.blob(),
  };
}

function nextFrame() {
  return new Promise((resolve) => requestAnimationFrame(() => resolve()));
}

// Put a fetched image on an <img>: resolves once it is decoded (the next animation frame
// paints it); the previous blob URL is given back.
function showImage(img, result, objectURL) {
  const old = img.src;
  return new Promise((resolve) => {
    img.onload = img.onerror = () => {
      if (old.startsWith("blob:") && old !== img.src) URL.revokeObjectURL(old);
      resolve();
    };
    img.dataset.url = result.url;
    img.dataset.chain = result.chain;
    img.dataset.proxy = result.proxy ? "1" : "0";
    img.src = objectURL || URL.createObjectURL(result.blob);
  });
}

async function paint(list, results) {
  await Promise.all(list.map((slot, i) => (results[i].painted ? null : showImage(slot.img, results[i]))));
  for (const r of results) r.painted = true;
  await nextFrame();
  paints += 1;
  document.body.dataset.painted = String(paints);
}

function record(kind, since) {
  if (since === null) return;
  const ms = performance.now() - since;
  latency[kind].push(ms);
  if (latency[kind].length > LATENCY_KEEP) latency[kind].shift();
  return ms;
}

// ---- still rendering --------------------------------------------------------------------

function scheduleRender() {
  if (state.inputAt === null) state.inputAt = performance.now();
  if (player.playing) {
    restartPlayback();
    return;
  }
  pending = true;
  if (!inflight) pump();
}

// While a slider is dragged only proxies are asked for: an exact view started between two
// moves would take the cores from the next proxy.
const EXACT_AFTER_MS = 80;

function idle(ms) {
  return new Promise((resolve) => setTimeout(resolve, ms));
}

function busy(on) {
  $("busy").hidden = !on;
  document.body.dataset.busy = on ? "1" : "0";
}

async function pump() {
  pending = false;
  inflight = true;
  busy(true);
  const since = state.inputAt;
  state.inputAt = null;
  const frame = currentFrame();
  const list = slots();
  const sides = list.map((slot) => slot.side);
  try {
    const proxy = proxyHelps();
    let results = await Promise.all(list.map((slot, i) => fetchUnlessShown(
      slot.img, renderURL(frame, sides[i], slot.view, { proxy }), renderURL(frame, sides[i], slot.view))));
    if (player.playing) throw new Error("superseded");
    record("fetched", since);
    await paint(list, results);
    const first = record("first", since);
    const proxied = results.some((r) => r.proxy);
    if (since !== null && proxied) latency.proxies += 1;
    if (proxied && !pending) await idle(EXACT_AFTER_MS);
    if (proxied && !pending) {
      // The exact view of the same frame replaces the proxy, once the slider rests.
      results = await Promise.all(list.map((slot, i) => (results[i].proxy
        ? fetchImage(renderURL(frame, sides[i], slot.view)) : results[i])));
      if (!pending && !player.playing) await paint(list, results);
    }
    if (!pending && !player.playing) {
      const exact = record("exact", since);
      if (since !== null) {
        $("latency").textContent = `updated in ${Math.round(first)} ms` + (proxied ? ` (exact ${Math.round(exact)} ms)` : "");
      }
      list.forEach((slot, i) => { if (!PLAIN.has(slot.view)) state.canonical[slot.side] = results[i].chain; });
      showChain();
      $("full-link").href = renderURL(frame, sides[sides.length - 1], list[list.length - 1].view, { full: true });
      showError("");
      renders += 1;
      document.body.dataset.rendered = String(renders);
    }
  } catch (err) {
    if (err.message !== "superseded") showError(err.message);
  }
  inflight = false;
  busy(false);
  if (pending && !player.playing) pump();
}

// ---- playback ---------------------------------------------------------------------------

const AHEAD = 8; // frames fetched ahead of the playhead (the page's cache holds no more)
const PARALLEL = 2; // requests in flight while playing
const player = {
  playing: false, generation: 0, cache: new Map(), inflight: 0, clock: null, startIndex: 0, lastShown: -1,
  lastStep: -1, shownAt: [], shown: 0, dropped: 0, renderMs: 0,
};

function rangeLength() {
  return state.outIndex - state.inIndex + 1;
}

// The frame index ``steps`` frames after ``start`` in the in/out range (looping), or -1 past
// the out point without loop.
function advance(start, steps) {
  const pos = start - state.inIndex + steps;
  if (pos < rangeLength()) return state.inIndex + pos;
  return $("loop").checked ? state.inIndex + (pos % rangeLength()) : -1;
}

function forget(entry) {
  for (const url of entry.urls || []) URL.revokeObjectURL(url);
}

function dropCache() {
  for (const entry of player.cache.values()) forget(entry);
  player.cache.clear();
}

function restartPlayback() {
  player.generation += 1;
  dropCache();
  player.startIndex = currentIndex();
  player.clock = null; // starts when the first frame is ready
  player.lastShown = -1;
  player.lastStep = -1;
}

function play() {
  if (player.playing || !state.frames.length) return;
  const i = currentIndex();
  if (i < state.inIndex || i >= state.outIndex) setIndex(state.inIndex);
  player.playing = true;
  player.shownAt = [];
  restartPlayback();
  document.body.dataset.playing = "1";
  $("play").textContent = "||";
  $("play").setAttribute("aria-label", "pause");
  requestAnimationFrame(tick);
}

function pause() {
  if (!player.playing) return;
  player.playing = false;
  player.generation += 1;
  dropCache();
  document.body.dataset.playing = "0";
  $("play").innerHTML = "&#x25B6;&#xFE0E;";
  $("play").setAttribute("aria-label", "play");
  state.inputAt = null;
  pending = true;
  if (!inflight) pump(); // the exact view of the frame it stopped on
}

function togglePlay() {
  if (player.playing) pause(); else play();
}

async function fetchAhead(index) {
  const entry = { ready: false, urls: null, results: null };
  const generation = player.generation;
  player.cache.set(index, entry);
  player.inflight += 1;
  const started = performance.now();
  try {
    const list = slots();
    const frame = state.frames[index];
    const results = await Promise.all(list.map((slot) => fetchImage(renderURL(frame, slot.side, slot.view,
                                                                              { proxy: proxyHelps() }))));
    const urls = results.map((r) => URL.createObjectURL(r.blob));
    entry.urls = urls;
    // Decoded now, so showing it later costs no decode on the playhead's frame.
    await Promise.all(urls.map((u) => { const im = new Image(); im.src = u; return im.decode().catch(() => null); }));
    if (generation !== player.generation || player.cache.get(index) !== entry) {
      forget(entry);
      return;
    }
    entry.results = results;
    entry.ready = true;
    const ms = performance.now() - started;
    player.renderMs = player.renderMs ? 0.8 * player.renderMs + 0.2 * ms : ms;
  } catch (err) {
    if (generation === player.generation) { showError(err.message); pause(); }
    forget(entry);
  } finally {
    player.inflight -= 1;
  }
}

// Show a fetched frame; ``step`` counts the frame times since the clock started, so the frames
// the playhead passed without showing are counted as dropped (also across loops).
function showEntry(index, entry, now, step) {
  const list = slots();
  list.forEach((slot, i) => { showImage(slot.img, entry.results[i], entry.urls[i]); });
  entry.urls = null; // the <img>s own them now
  player.cache.delete(index);
  if (player.lastStep >= 0 && step > player.lastStep + 1) player.dropped += step - player.lastStep - 1;
  player.lastShown = index;
  player.lastStep = step;
  player.shown += 1;
  player.shownAt.push(now);
  while (player.shownAt.length && now - player.shownAt[0] > 1000) player.shownAt.shift();
  setIndex(index);
  list.forEach((slot, i) => { if (!PLAIN.has(slot.view)) state.canonical[slot.side] = entry.results[i].chain; });
  document.body.dataset.shown = String(player.shown);
  document.body.dataset.dropped = String(player.dropped);
}

function tick(now) {
  if (!player.playing) return;
  let target, step = 0;
  if (player.clock === null) {
    target = player.startIndex;
    const first = player.cache.get(target);
    if (first && first.ready) player.clock = now;
  } else {
    step = Math.floor((now - player.clock) * state.fps / 1000);
    target = advance(player.startIndex, step);
    if (target < 0) {
      pause();
      return;
    }
  }
  const entry = player.cache.get(target);
  if (entry && entry.ready && target !== player.lastShown) showEntry(target, entry, now, step);
  // Fetch from the first frame a request can still make in time; forget frames behind.
  const late = player.clock === null ? 0 : Math.min(2 * AHEAD, Math.ceil(player.renderMs * state.fps / 1000));
  const wanted = new Set();
  for (let k = 0; k < AHEAD + late; k++) {
    const index = advance(target, k);
    if (index < 0) break;
    wanted.add(index);
    if (k >= late && !player.cache.has(index) && player.inflight < PARALLEL && index !== player.lastShown) fetchAhead(index);
  }
  for (const [index, cached] of player.cache) {
    if (!wanted.has(index)) { forget(cached); player.cache.delete(index); }
  }
  const fps = player.clock === null ? 0 : player.shownAt.length / Math.min(1, Math.max(0.001, (now - player.clock) / 1000));
  $("fps-label").textContent = `${fps.toFixed(1)} of ${state.fps} fps, ${player.dropped} dropped`;
  document.body.dataset.fps = fps.toFixed(2);
  requestAnimationFrame(tick);
}

// ---- layout -----------------------------------------------------------------------------

function applyLayout() {
  const compare = comparing();
  const single = compare || $("layout").value === "single";
  $("single-view").hidden = !single;
  $("layout").hidden = compare;
  $("layout-label").textContent = compare ? "View" : "Layout";
  $("images").hidden = compare;
  $("compare-images").hidden = !compare;
  $("compare-images").className = $("compare").value === "side" ? "side" : "wipe";
  $("images").className = single ? "single" : "side";
  const shown = new Set(visibleViews());
  for (const fig of document.querySelectorAll("#images figure")) fig.hidden = !shown.has(fig.dataset.view);
  applySplit();
}

function applySplit() {
  const pct = `${(state.split * 100).toFixed(2)}%`;
  $("img-b").style.clipPath = $("compare").value === "wipe" ? `inset(0 0 0 ${pct})` : "";
  $("split").style.left = pct;
  document.body.dataset.split = state.split.toFixed(3);
}

function wipeDragging() {
  const stack = $("stack");
  let dragging = false;
  const moveTo = (event) => {
    const box = stack.getBoundingClientRect();
    if (box.width <= 0) return;
    state.split = Math.max(0, Math.min(1, (event.clientX - box.left) / box.width));
    applySplit();
  };
  stack.addEventListener("pointerdown", (event) => {
    if ($("compare").value !== "wipe") return;
    dragging = true;
    stack.setPointerCapture(event.pointerId);
    moveTo(event);
    event.preventDefault();
  });
  stack.addEventListener("pointermove", (event) => { if (dragging) moveTo(event); });
  const stop = () => { dragging = false; };
  stack.addEventListener("pointerup", stop);
  stack.addEventListener("pointercancel", stop);
}

function setEdit(side) {
  state.edit = side;
  for (const s of SIDES) $(`edit-${s.toLowerCase()}`).setAttribute("aria-pressed", String(s === side));
  document.body.dataset.edit = side;
  setSaveLabel();
  buildControls();
  showChain();
  if (side === "B" && !comparing()) { $("compare").value = "wipe"; applyLayout(); scheduleRender(); }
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

function moveFilter(list, i, delta) {
  const j = i + delta;
  if (j < 0 || j >= list.length) return;
  [list[i], list[j]] = [list[j], list[i]];
  buildControls();
  scheduleRender();
}

// The controls of one chain (``list``, edited in place) into ``host``.
function chainControls(list, host) {
  if (!list.length) {
    const empty = document.createElement("p");
    empty.className = "muted";
    empty.textContent = "No filters: W is used as rendered. Add a filter or apply a preset.";
    host.append(empty);
  }
  list.forEach((f, i) => {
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
    for (const [text, label, action] of [["\u2191", "move up", () => moveFilter(list, i, -1)],
                                         ["\u2193", "move down", () => moveFilter(list, i, 1)],
                                         ["\u2715", "remove", () => { list.splice(i, 1); buildControls(); scheduleRender(); }]]) {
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

// Several lights: a group of controls per light, labelled by its name; the chosen one is where
// Add filter and Apply preset go (and what Save writes).
function lightGroup(k) {
  const weight = state.weights[k];
  const group = document.createElement("fieldset");
  group.className = "light";
  group.dataset.light = weight.light || weight.label;
  const legend = document.createElement("legend");
  const pick = document.createElement("button");
  pick.className = "side-button";
  pick.textContent = weight.light || weight.label;
  pick.title = `Add filter and Apply preset go to ${weight.label}`;
  pick.setAttribute("aria-pressed", String(k === state.weight));
  pick.addEventListener("click", () => { state.weight = k; buildControls(); setSaveLabel(); });
  legend.append(pick);
  group.append(legend);
  chainControls(state.chains[state.edit][k], group);
  return group;
}

// A ramp: a slider per painting's knot (the W value that gives it), kept strictly increasing.
function knotControls(host) {
  const knots = state.knots[state.edit];
  const group = document.createElement("fieldset");
  group.className = "knots";
  const legend = document.createElement("legend");
  legend.textContent = `ramp knots (${state.ramp.basis})`;
  group.append(legend);
  const lo = Math.min(0, knots[0]), hi = Math.max(1, knots[knots.length - 1]);
  knots.forEach((value, k) => {
    const row = document.createElement("div");
    row.className = "param";
    const label = document.createElement("label");
    label.textContent = state.ramp.paintings[k];
    const slider = document.createElement("input");
    slider.type = "range";
    slider.name = `knot-${k}`;
    slider.dataset.knot = String(k);
    slider.min = String(lo);
    slider.max = String(hi);
    slider.step = "0.01";
    slider.value = String(value);
    const shown = document.createElement("span");
    shown.className = "unit";
    shown.textContent = String(value);
    slider.addEventListener("input", () => {
      const below = k > 0 ? knots[k - 1] + 0.01 : -Infinity, above = k < knots.length - 1 ? knots[k + 1] - 0.01 : Infinity;
      const v = Number(Math.min(above, Math.max(below, Number(slider.value))).toFixed(2));
      slider.value = String(v);
      knots[k] = v;
      shown.textContent = String(v);
      scheduleRender();
    });
    row.append(label, slider, shown);
    group.append(row);
  });
  host.append(group);
}

function buildControls() {
  const host = $("chain");
  host.replaceChildren();
  if (several()) state.weights.forEach((_, k) => host.append(lightGroup(k)));
  else chainControls(edited(), host);
  if (state.ramp) knotControls(host);
}

// The captions of the views of one light: its weight's and its painting's labels.
function lightCaptions() {
  const weight = state.weights[state.viewLight];
  const caption = (view, text) => { document.querySelector(`figure[data-view="${view}"] figcaption`).textContent = text; };
  caption("w", weight.label);
  caption("w_filtered", `${weight.label} as blended`);
  caption("t1", weight.painting);
}

function setSaveLabel() {
  const weight = several() ? ` ${state.weights[state.weight].label}` : "";
  $("save").textContent = `Save ${state.edit}${weight}`;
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
    state.chains[state.edit][state.weight] = data.filters;
    buildControls();
    scheduleRender();
  } catch (err) {
    showError(err.message);
  }
}

// Save writes the chain of the side being edited, and nothing is written without it.
async function save() {
  $("save-status").textContent = "saving...";
  const side = state.edit;
  try {
    const data = await getJSON("/api/save", {
      method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify({ chain: chainText(side) }),
    });
    $("save-status").textContent = `saved ${side} to ${data.saved}`;
    document.body.dataset.saved = data.chain;
    document.body.dataset.savedSide = side;
    state.canonical[side] = data.chain;
    showChain();
    showError("");
  } catch (err) {
    $("save-status").textContent = "not saved";
    showError(err.message);
  }
}

// Save recipe writes the edited side's whole look (every input, each weight's chain, a ramp's
// knots) as a recipe that `bary-comp render` renders.
async function saveRecipe() {
  $("save-status").textContent = "saving...";
  const side = state.edit;
  const look = { target: "recipe", chains: state.chains[side].map(chainOf) };
  if (state.ramp) look.knots = state.knots[side].join(",");
  try {
    const data = await getJSON("/api/save", {
      method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(look),
    });
    $("save-status").textContent = `saved ${side} as the recipe ${data.saved}: ${data.recipe_command}`;
    document.body.dataset.savedRecipe = data.look;
    showError("");
  } catch (err) {
    $("save-status").textContent = "not saved";
    showError(err.message);
  }
}

function onKey(event) {
  const target = event.target;
  const tag = target && target.tagName;
  if (tag === "INPUT" || tag === "SELECT" || tag === "TEXTAREA") return; // typing and sliders keep their keys
  if (event.ctrlKey || event.metaKey || event.altKey) return;
  if (tag === "BUTTON" && (event.key === " " || event.key === "Enter")) return;
  const actions = {
    " ": togglePlay,
    ArrowLeft: () => step(-1),
    ArrowRight: () => step(1),
    Home: () => jump(state.inIndex),
    End: () => jump(state.outIndex),
    "[": markIn,
    "]": markOut,
  };
  const action = actions[event.key];
  if (!action) return;
  event.preventDefault();
  action();
}

function resolutionOptions(st) {
  const select = $("resolution");
  for (const w of st.preview_widths) select.append(new Option(`${w} px`, String(w), false, w === st.preview_width));
  select.append(new Option(`full (${st.width} px)`, "full", false, st.preview_width >= st.width));
  state.width = select.value === "full" ? "full" : Number(select.value);
}

async function init() {
  try {
    const [st, listing] = await Promise.all([getJSON("/api/state"), getJSON("/api/filters")]);
    state.frames = st.frames;
    state.weights = st.weights.map((w) => ({ label: w.label, light: w.light, painting: w.painting }));
    state.chains.A = st.weights.map((w) => w.filters);
    state.chains.B = st.weights.map(() => []);
    state.ramp = st.ramp;
    if (st.ramp) state.knots = { A: [...st.ramp.knots], B: [...st.ramp.knots] };
    state.canonical.A = st.chain;
    state.fps = st.fps;
    state.frameWidth = st.width;
    state.outIndex = st.frames.length - 1;
    for (const f of listing.filters) state.filters[f.name] = f;
    const named = Object.entries(st.inputs).map(([label, path]) => `${label} ${path}`).join(" | ");
    if (several()) {
      // The views T1 and W show the painting and weight of the light the Light menu picks (W
      // as blended: after its chain and the weight policy); the first one to begin with.
      const pick = $("view-light");
      state.weights.forEach((w, k) => pick.append(new Option(w.light, String(k), false, k === 0)));
      pick.hidden = $("view-light-label").hidden = false;
      pick.addEventListener("change", () => { state.viewLight = Number(pick.value); lightCaptions(); scheduleRender(); });
      lightCaptions();
    }
    $("inputs").textContent = `${named} | ${st.width}x${st.height}, ${st.fps} fps, blend ${st.blend_space} in ${st.working_space}`;
    resolutionOptions(st);
    const slider = $("frame");
    slider.max = String(Math.max(0, state.frames.length - 1));
    setIndex(Math.max(0, state.frames.indexOf(st.frame)));
    showRange();
    slider.addEventListener("input", () => { setIndex(currentIndex()); scheduleRender(); });
    for (const f of listing.filters) $("add-filter").append(new Option(`${f.name}: ${f.summary}`, f.name));
    for (const p of listing.presets) $("preset").append(new Option(`${p.name}: ${p.chain}`, p.name));
    $("add").addEventListener("click", () => { edited().push(defaults($("add-filter").value)); buildControls(); scheduleRender(); });
    $("apply-preset").addEventListener("click", applyPreset);
    $("save").addEventListener("click", save);
    $("save").title = `write ${st.save_path}`;
    $("save-recipe").addEventListener("click", saveRecipe);
    $("save-recipe").title = `write ${st.recipe_path}`;
    $("play").addEventListener("click", togglePlay);
    $("prev").addEventListener("click", () => step(-1));
    $("next").addEventListener("click", () => step(1));
    $("first").addEventListener("click", () => jump(state.inIndex));
    $("last").addEventListener("click", () => jump(state.outIndex));
    $("mark-in").addEventListener("click", markIn);
    $("mark-out").addEventListener("click", markOut);
    $("clear-range").addEventListener("click", () => { state.inIndex = 0; state.outIndex = state.frames.length - 1; showRange(); });
    $("edit-a").addEventListener("click", () => setEdit("A"));
    $("edit-b").addEventListener("click", () => setEdit("B"));
    $("b-from-a").addEventListener("click", () => {
      state.chains.B = structuredClone(state.chains.A);
      if (state.ramp) state.knots.B = [...state.knots.A];
      if (!comparing()) { $("compare").value = "wipe"; applyLayout(); }
      buildControls();
      scheduleRender();
    });
    $("b-none").addEventListener("click", () => { state.chains.B = state.weights.map(() => []); buildControls(); scheduleRender(); });
    $("resolution").addEventListener("change", () => {
      state.width = $("resolution").value === "full" ? "full" : Number($("resolution").value);
      scheduleRender();
    });
    for (const id of ["layout", "single-view", "compare"]) $(id).addEventListener("change", () => { applyLayout(); scheduleRender(); });
    document.addEventListener("keydown", onKey);
    wipeDragging();
    showChain();
    setEdit("A");
    applyLayout();
    document.body.dataset.ready = "1";
    scheduleRender();
  } catch (err) {
    showError(`cannot start: ${err.message}`);
  }
}

init();
