// The live view of fsa_evolve: a snapshot when the stream opens, then one event per change
// (server-sent events from /events). No polling, no reloads; the browser reconnects by itself.
"use strict";

const $ = (id) => document.getElementById(id);
let run = null;         // the run shown: {states, outcomes, steps, current, ...}
let evolution = null;   // the evolution shown: {points, champion, ...}

function text(id, value) { $(id).textContent = value; }

function shown() {
  $("waiting").hidden = run !== null || evolution !== null;
}

// --- the FSA run ---

function nodeId(name) { return "state:" + name; }

// The element of id `id` inside `box` (the drawings of the machines repeat state names).
function inside(box, id) { return box.querySelector(`[id="${CSS.escape(id)}"]`); }

function highlight(current, edge) {
  const box = $("fsa");
  for (const el of box.querySelectorAll("g.current")) el.classList.remove("current");
  for (const el of box.querySelectorAll("g.taken")) el.classList.remove("taken");
  const node = inside(box, nodeId(current));
  if (node) node.classList.add("current");
  if (edge) {
    const arrow = inside(box, edge);
    if (arrow) arrow.classList.add("taken");
  }
  box.dataset.current = current;   // what is highlighted, by name ("@outcome" at the end)
}

// Each fsa: skill's machine, drawn below the FSA: a box per machine, its file in the title.
function showMachines(machines) {
  $("machines").replaceChildren(...Object.entries(machines || {}).map(([skill, m]) => {
    const box = document.createElement("details");
    box.open = true;
    box.className = "machine";
    box.dataset.skill = skill;
    const title = document.createElement("summary");
    title.textContent = `${skill} (${m.fsa}), run by the states that call it`;
    const drawing = document.createElement("div");
    drawing.className = "drawing";
    drawing.innerHTML = m.svg;
    drawing.dataset.current = "";
    box.append(title, drawing);
    return box;
  }));
}

// Inside fsa: states, the state each machine on the way to `where` ("a/b/c") is in.
function highlightMachines(where) {
  const boxes = new Map([...$("machines").children].map((box) => [box.dataset.skill, box]));
  for (const box of boxes.values()) {
    for (const el of box.querySelectorAll("g.current")) el.classList.remove("current");
    box.querySelector(".drawing").dataset.current = "";
  }
  const names = (where || "").split("/").filter(Boolean);
  let states = run.states;
  for (let i = 0; i + 1 < names.length && states && states[names[i]]; i++) {
    const skill = states[names[i]].skill, box = boxes.get(skill);
    if (!box) break;
    const node = inside(box, nodeId(names[i + 1]));
    if (node) node.classList.add("current");
    box.querySelector(".drawing").dataset.current = names[i + 1];
    states = run.machines[skill].states;
  }
}

function stepLine(s) {
  const li = document.createElement("li");
  const where = [...s.path, s.state].join("/");
  li.textContent = `${where} --${s.outcome}--> ${s.to}`;
  li.dataset.state = s.state;
  li.dataset.outcome = s.outcome;
  if (s.path.length) li.classList.add("nested");
  return li;
}

// What the skills share, one row per key: the value as JSON, cut short when long.
function showBoard(board) {
  const entries = Object.entries(board || {}).sort(([a], [b]) => (a < b ? -1 : a > b ? 1 : 0));
  $("board").querySelector("tbody").replaceChildren(...entries.map(([key, value]) => {
    const tr = document.createElement("tr");
    const json = JSON.stringify(value);
    for (const cell of [key, json.length > 120 ? json.slice(0, 119) + "\u2026" : json]) {
      const td = document.createElement("td");
      td.textContent = cell;
      tr.appendChild(td);
    }
    tr.dataset.key = key;
    return tr;
  }));
  $("board-empty").hidden = entries.length > 0;
}

function showRun(r) {
  run = r;
  $("run-panel").hidden = false;
  text("run-number", String(r.number));
  text("run-fsa", r.fsa);
  $("fsa").innerHTML = r.svg;
  showMachines(r.machines);
  const steps = $("steps");
  steps.replaceChildren(...r.steps.map(stepLine));
  const body = $("params").querySelector("tbody");
  body.replaceChildren(...Object.entries(r.states).map(([name, s]) => {
    const tr = document.createElement("tr");
    for (const value of [name, s.skill, s.params.join(", ") || "none"]) {
      const td = document.createElement("td");
      td.textContent = value;
      tr.appendChild(td);
    }
    return tr;
  }));
  const last = r.steps.length ? r.steps[r.steps.length - 1] : null;
  highlight(r.current, last && !last.path.length ? last.edge : null);
  highlightMachines(r.running ? r.state : "");
  showBoard(r.blackboard);
  showStatus(r);
  shown();
}

function showStatus(s) {
  const outcome = $("run-outcome");
  if (s.running) {
    text("run-state", `step ${s.step + 1}: ${s.state || run.current} [${s.skill}], ${s.elapsed.toFixed(1)} s`);
    outcome.textContent = "";
    outcome.className = "outcome";
    text("run-reason", "");
  } else if (s.outcome) {
    text("run-state", `ended after ${s.step} step(s), ${s.elapsed.toFixed(1)} s:`);
    outcome.textContent = s.outcome;
    outcome.className = "outcome " + s.outcome;
    text("run-reason", s.reason || "");
  } else {
    text("run-state", `stopped after ${s.step} step(s), ${s.elapsed.toFixed(1)} s:`);
    outcome.textContent = "unknown";
    outcome.className = "outcome unknown";
    text("run-reason", s.reason || "");
  }
}

function onStatus(s) {
  if (run === null) return;
  Object.assign(run, s);
  if (s.current !== $("fsa").dataset.current) highlight(s.current, null);
  highlightMachines(run.running ? run.state : "");
  showBoard(run.blackboard);
  showStatus(run);
}

function onStep(s) {
  if (run === null) return;
  run.steps.push(s);
  const steps = $("steps");
  steps.appendChild(stepLine(s));
  steps.parentElement.scrollTop = steps.parentElement.scrollHeight;
  if (!s.path.length) highlight(s.current, s.edge);
  run.blackboard = s.blackboard;
  showBoard(run.blackboard);
}

// --- the evolution ---

function plot(points) {
  const svg = $("plot"), W = 480, H = 260, L = 48, R = 10, T = 10, B = 30;
  const axes = svg.querySelector(".axes");
  axes.replaceChildren();
  if (!points.length) return;
  const gens = points.map((p) => p.generation);
  const values = points.flatMap((p) => [p.best, p.mean]).filter(Number.isFinite);
  const g0 = Math.min(...gens), g1 = Math.max(...gens, g0 + 1);
  let v0 = Math.min(0, ...values), v1 = Math.max(...values, v0 + 1e-9);
  const x = (g) => L + (W - L - R) * (g - g0) / (g1 - g0);
  const y = (v) => T + (H - T - B) * (1 - (Math.min(Math.max(v, v0), v1) - v0) / (v1 - v0));
  const line = (key) => points.filter((p) => Number.isFinite(p[key]))
    .map((p) => `${x(p.generation).toFixed(1)},${y(p[key]).toFixed(1)}`).join(" ");
  svg.querySelector("polyline.best").setAttribute("points", line("best"));
  svg.querySelector("polyline.mean").setAttribute("points", line("mean"));
  const ns = "http://www.w3.org/2000/svg";
  const add = (tag, attrs, content) => {
    const el = document.createElementNS(ns, tag);
    for (const [k, v] of Object.entries(attrs)) el.setAttribute(k, v);
    if (content !== undefined) el.textContent = content;
    axes.appendChild(el);
  };
  add("line", {x1: L, y1: H - B, x2: W - R, y2: H - B});
  add("line", {x1: L, y1: T, x2: L, y2: H - B});
  add("text", {x: L - 4, y: y(v1) + 4, "text-anchor": "end"}, v1.toPrecision(3));
  add("text", {x: L - 4, y: y(v0) + 4, "text-anchor": "end"}, v0.toPrecision(3));
  add("text", {x: L, y: H - B + 14, "text-anchor": "middle"}, String(g0));
  add("text", {x: W - R, y: H - B + 14, "text-anchor": "end"}, String(g1));
  add("text", {x: (L + W) / 2, y: H - 4, "text-anchor": "middle"}, "generation");
}

function clock(seconds) {
  if (!Number.isFinite(seconds) || seconds < 0) return "unknown";
  const s = Math.round(seconds), m = Math.floor(s / 60);
  return m ? `${m} min ${s % 60} s` : `${s} s`;
}

function showEvolution(e) {
  const fresh = evolution === null || e.fresh;
  evolution = e;
  $("evolution-panel").hidden = false;
  text("evo-task", e.task);
  text("evo-seed", String(e.seed));
  const end = e.finished ? `finished (${e.stop_reason})`
    : e.lost ? `stopped: ${e.lost}` : `${clock(e.seconds_left)} left at most`;
  text("evo-line", `generation ${e.generation + 1} of ${e.generations}: best ${e.best.toFixed(3)} ` +
    `(${Math.round(100 * e.best_success_rate)} % of trials), mean ${e.mean.toFixed(3)}, ` +
    `best so far ${e.best_so_far.toFixed(3)}; ${e.evaluations} evaluations, ` +
    `${e.evaluations_per_second.toFixed(0)} per second; ${end}`);
  const held = e.holdout;
  text("evo-holdout", held
    ? `champion on ${held.trials} held-out scenarios (generation ${held.generation + 1}): ` +
      `${(100 * held.success_rate).toFixed(1)} % success (95 % CI ${(100 * held.ci95[0]).toFixed(1)} % to ` +
      `${(100 * held.ci95[1]).toFixed(1)} %), ${held.successes} of ${held.trials}`
    : "champion on held-out scenarios: not measured yet");
  plot(e.points);
  const champion = $("champion");
  if (e.champion && (fresh || champion.dataset.svg !== e.champion.svg)) {
    champion.innerHTML = e.champion.svg;
    champion.dataset.svg = e.champion.svg;
  }
  shown();
}

// --- the stream ---

function connect() {
  const stream = new EventSource("events");
  stream.onopen = () => { text("connection", "live"); $("connection").className = "up"; };
  stream.onerror = () => { text("connection", "reconnecting"); $("connection").className = "down"; };
  stream.addEventListener("snapshot", (ev) => {
    const s = JSON.parse(ev.data);
    if (s.run) showRun(s.run);
    if (s.evolution) showEvolution({...s.evolution, fresh: true});
  });
  stream.addEventListener("run", (ev) => showRun(JSON.parse(ev.data)));
  stream.addEventListener("status", (ev) => onStatus(JSON.parse(ev.data)));
  stream.addEventListener("step", (ev) => onStep(JSON.parse(ev.data)));
  stream.addEventListener("evolution", (ev) => showEvolution(JSON.parse(ev.data)));
}

connect();
