"use strict";
// The judging page of `cell judge serve`: one pair at a time, both images drawn with
// their grasp, a judgement by key or button, then the next pair the server gives.

// As `cell detect --overlay` draws a candidate (detection_overlay.rs): a yellow dot,
// the gripper's x (closing) red, y green, z (approach) blue. Sizes are in screen
// pixels and scaled up by how much smaller than the image the canvas is shown.
const AXIS_COLOURS = ["#e61e1e", "#1ec81e", "#285aff"];
const YELLOW = "#ffdc00";
const KEYS = { ArrowLeft: "left", a: "left", A: "left", ArrowRight: "right", l: "right", L: "right", t: "tie", T: "tie", ArrowDown: "tie" };

const $ = (id) => document.getElementById(id);
let current = null; // the pair shown, once both images are drawn
let busy = true;
let zoomed = true; // the models' crop (the cloth) rather than the whole image

function setBusy(b) {
  busy = b;
  for (const id of ["judge-left", "judge-tie", "judge-right"]) $(id).disabled = b;
}

function fail(message) {
  const e = $("error");
  e.textContent = message;
  e.hidden = false;
}

async function fetchState() {
  const r = await fetch("/api/state", { cache: "no-store" });
  if (!r.ok) throw new Error(`the server answered ${r.status}`);
  return r.json();
}

function loadImage(src) {
  return new Promise((resolve, reject) => {
    const img = new Image();
    img.onload = () => resolve(img);
    img.onerror = () => reject(new Error(`${src} did not load (see the server's log)`));
    img.src = src;
  });
}

// The part of the image to show, whole pixels within it.
function viewOf(img, view) {
  const [w, h] = [img.naturalWidth, img.naturalHeight];
  if (!zoomed || !view) return [0, 0, w, h];
  const x0 = Math.max(0, Math.floor(view[0]));
  const y0 = Math.max(0, Math.floor(view[1]));
  const x1 = Math.min(w, Math.ceil(view[2]));
  const y1 = Math.min(h, Math.ceil(view[3]));
  return x1 - x0 < 16 || y1 - y0 < 16 ? [0, 0, w, h] : [x0, y0, x1, y1];
}

function draw(canvas, img, grasp, view) {
  const [x0, y0, x1, y1] = viewOf(img, view);
  canvas.width = x1 - x0;
  canvas.height = y1 - y0;
  const ctx = canvas.getContext("2d");
  ctx.drawImage(img, x0, y0, canvas.width, canvas.height, 0, 0, canvas.width, canvas.height);
  ctx.translate(-x0, -y0);
  const s = Math.max(1, canvas.width / Math.max(1, canvas.clientWidth));
  ctx.lineCap = "round";
  // A ring rather than the overlay's disc, under the axes: the point stays visible
  // and so do short, foreshortened axes.
  for (const [colour, width] of [["#000", 4.5], [YELLOW, 2.5]]) {
    ctx.beginPath();
    ctx.arc(grasp.pixel[0], grasp.pixel[1], 8 * s, 0, 2 * Math.PI);
    ctx.strokeStyle = colour;
    ctx.lineWidth = width * s;
    ctx.stroke();
  }
  if (grasp.origin && grasp.axes) {
    grasp.axes.forEach((end, i) => {
      if (!end) return;
      ctx.strokeStyle = AXIS_COLOURS[i];
      ctx.lineWidth = 3 * s;
      ctx.beginPath();
      ctx.moveTo(grasp.origin[0], grasp.origin[1]);
      ctx.lineTo(end[0], end[1]);
      ctx.stroke();
    });
  }
}

function showDone(state) {
  current = null;
  setBusy(true);
  for (const id of ["pair", "buttons", "legend"]) $(id).hidden = true;
  $("image-name").textContent = "";
  $("done-total").textContent = state.total;
  $("done-out").textContent = state.out;
  $("done-command").textContent = `cell eval elo ${state.out}`;
  $("done").hidden = false;
  document.body.dataset.done = "true";
}

async function show(state) {
  $("progress").textContent = state.pair ? `${state.pair.number} / ${state.total}` : `${state.total} / ${state.total}`;
  if (!state.pair) return showDone(state);
  const p = state.pair;
  setBusy(true);
  const main = $("pair");
  for (const id of ["pair", "buttons", "legend"]) $(id).hidden = false;
  $("image-name").textContent = p.image;
  main.dataset.pair = p.index;
  main.dataset.image = p.image;
  main.dataset.leftModel = p.models.left;
  main.dataset.rightModel = p.models.right;
  delete main.dataset.shown;
  // Keys and buttons wait for both images: nobody judges a pair not yet seen.
  p.images = await Promise.all([loadImage(p.left.src), loadImage(p.right.src)]);
  redraw(p);
  current = p;
  main.dataset.shown = p.index;
  setBusy(false);
}

function redraw(p) {
  draw($("left"), p.images[0], p.left.grasp, p.view);
  draw($("right"), p.images[1], p.right.grasp, p.view);
  $("zoom-label").textContent = zoomed ? "Whole image" : "Zoom to the cloth";
  $("zoom").hidden = !p.view;
}

function toggleZoom() {
  zoomed = !zoomed;
  if (current) redraw(current);
}

async function judge(side) {
  if (busy || !current) return;
  setBusy(true);
  const pair = current;
  current = null;
  try {
    const r = await fetch("/api/judge", {
      method: "POST",
      headers: { "Content-Type": "application/json" },
      body: JSON.stringify({ pair: pair.index, result: side }),
    });
    const body = await r.json();
    if (r.ok) {
      $("error").hidden = true;
    } else {
      fail(body.error || `the server answered ${r.status}`);
    }
    await show(r.ok ? body : body.state || (await fetchState()));
  } catch (e) {
    fail(`Stopped: ${e.message}. The judgements made so far are saved; reload the page once the server runs.`);
  }
}

document.addEventListener("keydown", (e) => {
  if (e.altKey || e.ctrlKey || e.metaKey || e.repeat) return;
  if (e.key === "z" || e.key === "Z") return toggleZoom();
  const side = KEYS[e.key];
  if (!side) return;
  e.preventDefault();
  judge(side);
});
$("judge-left").addEventListener("click", () => judge("left"));
$("judge-tie").addEventListener("click", () => judge("tie"));
$("judge-right").addEventListener("click", () => judge("right"));
$("zoom").addEventListener("click", toggleZoom);
// Line widths follow the shown size: draw again when it changes.
window.addEventListener("resize", () => current && redraw(current));

fetchState()
  .then(show)
  .catch((e) => fail(`Stopped: ${e.message}. Reload the page once the server runs.`));
