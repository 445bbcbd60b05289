// The live view: each server-sent event is the mission's state, as /state.json gives it.
"use strict";

const chosen = new Map();  // node index -> open or closed, where the user clicked
const COLOURS = { pink: "#ff69b4", green: "#2e9e3e", blue: "#2864dc" };
const LOST = " (connection lost: the mission ended, or the server is unreachable; retrying)";
let cameraStamp = null;

// An HTML element, or an SVG one when the attributes say svg.
function element(tag, attributes = {}, text = "") {
  const node = attributes.svg ? document.createElementNS("http://www.w3.org/2000/svg", tag)
    : document.createElement(tag);
  for (const [name, value] of Object.entries(attributes)) if (name !== "svg") node.setAttribute(name, value);
  if (text) node.textContent = text;
  return node;
}

// Only open nodes have their children drawn: the whole tree is over 300 nodes. The
// drawn nodes are rebuilt only when which of them are open changes (the running branch
// moved, or a click); otherwise an update sets only the statuses and feedback that
// changed, so the browser redoes little layout (it shares the robot's laptop's cores).
const drawn = { key: null, labels: new Map() };
let latest = null;

function isOpen(state, running, index) {
  return chosen.has(index) ? chosen.get(index) : running.has(index);
}

function showTree(state) {
  const children = state.tree.map(() => []);
  state.tree.forEach((node, index) => { if (node.parent >= 0) children[node.parent].push(index); });
  const running = new Set(state.running);
  const opened = [];
  (function walk(index) {
    if (!children[index].length || !isOpen(state, running, index)) return;
    opened.push(index);
    children[index].forEach(walk);
  })(0);
  const key = `${state.tree.length}:${opened.join(",")}`;
  if (key === drawn.key) {
    for (const [index, label] of drawn.labels) setLabel(label, state.tree[index]);
  } else {
    drawn.key = key;
    drawn.labels = new Map();
    const list = element("ul");
    if (state.tree.length) list.append(item(state, children, new Set(opened), 0));
    document.getElementById("tree").replaceChildren(list);
  }
  const tree = document.getElementById("tree");
  tree.dataset.tick = state.tick;
  tree.dataset.nodes = state.tree.length;
}

function item(state, children, opened, index) {
  const node = state.tree[index];
  const label = element("span", { "data-node": index });
  const parts = { root: label, status: element("span"), feedback: element("span", { class: "feedback" }),
                  shown: {} };
  label.append(parts.status, node.name, " ", parts.feedback);
  setLabel(parts, node);
  drawn.labels.set(index, parts);
  const li = element("li");
  if (!children[index].length) { li.append(label); return li; }
  const details = element("details");
  details.open = opened.has(index);
  const summary = element("summary");
  summary.append(label);
  summary.addEventListener("click", (event) => {
    event.preventDefault();
    chosen.set(index, !opened.has(index));
    drawn.key = null;
    showTree(latest);
  });
  details.append(summary);
  if (details.open) {
    const list = element("ul");
    list.append(...children[index].map(child => item(state, children, opened, child)));
    details.append(list);
  }
  li.append(details);
  return li;
}

// Writes a node's status and feedback into its label, touching only what changed.
function setLabel(parts, node) {
  if (parts.shown.status !== node.status) {
    parts.status.className = `status ${node.status}`;
    parts.status.textContent = node.status;
    parts.shown.status = node.status;
  }
  if (parts.shown.feedback !== node.feedback) {
    parts.feedback.textContent = node.feedback;
    parts.shown.feedback = node.feedback;
  }
}

function showCamera(state) {
  if (state.camera_stamp === null || state.camera_stamp === cameraStamp) return;
  cameraStamp = state.camera_stamp;
  const camera = document.getElementById("camera");
  camera.src = `camera.jpg?stamp=${cameraStamp}`;
  camera.dataset.stamp = cameraStamp;
}

const shownAs = new Map();  // part of the page -> the JSON it was last drawn from

// Whether ``value`` differs from what the part ``id`` last showed (and remembers it).
function changed(id, value) {
  const text = JSON.stringify(value);
  if (shownAs.get(id) === text) return false;
  shownAs.set(id, text);
  return true;
}

function showBelief(belief) {
  if (!changed("belief", belief)) return;
  const svg = document.getElementById("belief");
  const points = belief.seen.map(s => [s.x, s.y]);
  if (belief.robot) points.push([belief.robot.x, belief.robot.y]);
  // At least 2 m across, centred on what is known; x to the right, y up.
  const xs = points.map(p => p[0]), ys = points.map(p => p[1]);
  const cx = xs.length ? (Math.min(...xs) + Math.max(...xs)) / 2 : 0;
  const cy = ys.length ? (Math.min(...ys) + Math.max(...ys)) / 2 : 0;
  const span = Math.max(2, ...xs.map(x => 2.4 * Math.abs(x - cx)), ...ys.map(y => 2.4 * Math.abs(y - cy)));
  const scale = 360 / span;
  const at = (x, y) => [180 + (x - cx) * scale, 180 - (y - cy) * scale];
  const parts = [];
  const target = belief.target;
  for (const seen of belief.seen) {
    const [x, y] = at(seen.x, seen.y);
    const aimed = target && target.kind === seen.kind && target.name === seen.name;
    if (seen.kind === "tag") {
      parts.push(element("rect", { svg: 1, x: x - 6, y: y - 6, width: 12, height: 12, fill: "#333" }));
      // Tag labels above, tube labels below: a tube placed at its tag stands just in front of it.
      parts.push(element("text", { svg: 1, x: x + 9, y: y - 4, "font-size": 12 }, `tag ${seen.name}`));
    } else {
      parts.push(element("circle", { svg: 1, cx: x, cy: y, r: 6, fill: COLOURS[seen.name] || "#888" }));
      parts.push(element("text", { svg: 1, x: x + 9, y: y + 14, "font-size": 12 }, seen.name));
    }
    if (aimed) {
      parts.push(element("circle", { svg: 1, cx: x, cy: y, r: 11, fill: "none", stroke: "#c62828",
        "stroke-width": 2, class: "target" }));
      if (belief.robot) {
        const [rx, ry] = at(belief.robot.x, belief.robot.y);
        parts.push(element("line", { svg: 1, x1: rx, y1: ry, x2: x, y2: y, stroke: "#c62828",
          "stroke-dasharray": "4 3" }));
      }
    }
  }
  if (belief.robot) {
    const [x, y] = at(belief.robot.x, belief.robot.y);
    const degrees = -belief.robot.yaw * 180 / Math.PI;
    parts.push(element("polygon", { svg: 1, points: "12,0 -8,-7 -8,7", fill: "#555", class: "robot",
      transform: `translate(${x.toFixed(1)} ${y.toFixed(1)}) rotate(${degrees.toFixed(1)})` }));
  }
  const bar = 0.5 * scale;  // a 0.5 m scale bar
  parts.push(element("line", { svg: 1, x1: 10, y1: 345, x2: 10 + bar, y2: 345, stroke: "#000", "stroke-width": 3 }));
  parts.push(element("text", { svg: 1, x: 10, y: 338, "font-size": 11 }, "0.5 m"));
  if (target) parts.push(element("text", { svg: 1, x: 10, y: 16, "font-size": 12 },
    `target: ${target.kind} ${target.name}`));
  svg.replaceChildren(...parts);
  svg.dataset.robot = belief.robot ? `${belief.robot.x},${belief.robot.y},${belief.robot.yaw}` : "";
}

function showTable(id, rows, rowClass = () => "") {
  if (!changed(id, rows)) return;
  const body = document.querySelector(`#${id} tbody`);
  body.replaceChildren(...rows.map((cells, index) => {
    const tr = element("tr", { class: rowClass(index) });
    tr.append(...cells.map(cell => element("td", {}, String(cell))));
    return tr;
  }));
}

function show(state) {
  latest = state;
  const tip = state.running.length ? state.tree[state.running[state.running.length - 1]].name : "nothing running";
  document.getElementById("status").textContent =
    `tick ${state.tick}, t = ${state.time.toFixed(1)} s, ${state.status}: ${tip}`;
  showTree(state);
  showCamera(state);
  showBelief(state.belief);
  showTable("plan", state.plan.map(s => [s.action, s.state, s.note, s.why]), index => state.plan[index].state);
  showTable("recoveries", state.recoveries.map(r => [r.time.toFixed(1), r.kind, r.step, r.cause]));
}

const events = new EventSource("events");
events.onmessage = (message) => show(JSON.parse(message.data));
// The browser retries on its own; the page says so once, until the next state arrives.
events.onerror = () => {
  const status = document.getElementById("status");
  if (!status.textContent.endsWith(LOST)) status.textContent += LOST;
};
