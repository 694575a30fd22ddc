// wireart kit viewer: no network, no library. KIT (inlined before this script) holds, per wire,
// the target polyline in the model's frame (mm), the bend steps, and the simulator's formed
// wire (in the wire's own frame) with the die position after each step.
//
// Views are orthographic with the model's +Y up (the OBJ convention, as on the sheets): a point
// p maps to the screen by the camera rotation R = Rx(pitch) · Ry(yaw) and a scale s:
// (x, y) = centre + s · ((R p)_x, −(R p)_y). Drag turns, the wheel zooms, a click
// picks the wire whose drawn segment is nearest the pointer (within 8 px).
"use strict";
(function () {
  const errors = [];
  window.addEventListener("error", (e) => {
    errors.push(String(e.message));
    document.body.dataset.errors = String(errors.length);
  });
  const body = document.body;
  body.dataset.errors = "0";
  const scene = document.getElementById("scene");
  const formedCanvas = document.getElementById("formed");
  const slider = document.getElementById("step");
  const info = document.getElementById("info");
  const table = document.getElementById("bends");
  const state = { yaw: 0.6, pitch: 0.35, zoom: 1, selected: -1, step: 0, drawn: 0 };

  function bounds(lists) {
    const lo = [Infinity, Infinity, Infinity];
    const hi = [-Infinity, -Infinity, -Infinity];
    for (const pts of lists) {
      for (const p of pts) {
        for (let k = 0; k < 3; k++) {
          lo[k] = Math.min(lo[k], p[k]);
          hi[k] = Math.max(hi[k], p[k]);
        }
      }
    }
    const c = [0, 1, 2].map((k) => (lo[k] + hi[k]) / 2);
    const r = Math.max(1e-9, Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) / 2);
    return { c, r };
  }

  function projector(canvas, box) {
    const cy = Math.cos(state.yaw), sy = Math.sin(state.yaw);
    const cp = Math.cos(state.pitch), sp = Math.sin(state.pitch);
    const w = canvas.width, h = canvas.height;
    const s = (0.45 * Math.min(w, h) * state.zoom) / box.r;
    return (p) => {
      const x = p[0] - box.c[0], y = p[1] - box.c[1], z = p[2] - box.c[2];
      const x1 = cy * x + sy * z, z1 = -sy * x + cy * z;
      const y1 = cp * y - sp * z1;
      return [w / 2 + s * x1, h / 2 - s * y1];
    };
  }

  function polyline(ctx, pts, project, colour, width) {
    if (pts.length < 2) return;
    ctx.strokeStyle = colour;
    ctx.lineWidth = width;
    ctx.beginPath();
    pts.forEach((p, i) => {
      const q = project(p);
      if (i === 0) ctx.moveTo(q[0], q[1]);
      else ctx.lineTo(q[0], q[1]);
    });
    ctx.stroke();
  }

  const sceneBox = bounds(KIT.wires.map((w) => w.target));

  function drawScene() {
    const ctx = scene.getContext("2d");
    ctx.clearRect(0, 0, scene.width, scene.height);
    const project = projector(scene, sceneBox);
    state.drawn = 0;
    KIT.wires.forEach((w, i) => {
      const picked = state.selected === i;
      const faded = state.selected >= 0 && !picked;
      polyline(ctx, w.target, project, faded ? "#d0d0d0" : w.colour, picked ? 4 : 2);
      state.drawn += 1;
    });
    if (state.selected >= 0) {
      const w = KIT.wires[state.selected];
      polyline(ctx, w.target, project, w.colour, 4);
    }
    body.dataset.drawn = String(state.drawn);
  }

  // The formed wire of the selected wire after `state.step` steps: the simulator's points up to
  // the die's position then (the part frame is the wire's own, so formed wire never moves).
  function formedPrefix(w) {
    const s = w.die_s[state.step - 1];
    const pts = [];
    for (let i = 0; i < w.formed.length; i++) {
      if (w.formed_s[i] <= s + 1e-6) pts.push(w.formed[i]);
    }
    return pts;
  }

  function drawFormed() {
    const ctx = formedCanvas.getContext("2d");
    ctx.clearRect(0, 0, formedCanvas.width, formedCanvas.height);
    if (state.selected < 0) return;
    const w = KIT.wires[state.selected];
    const project = projector(formedCanvas, bounds([w.formed]));
    polyline(ctx, w.formed, project, "#e4e4e4", 2);
    const pts = formedPrefix(w);
    polyline(ctx, pts, project, w.colour, 3);
    if (pts.length > 0) {
      const q = project(pts[pts.length - 1]);
      ctx.fillStyle = "#333";
      ctx.fillRect(q[0] - 4, q[1] - 4, 8, 8);
    }
    body.dataset.formedPoints = String(pts.length);
  }

  function fillTable(w) {
    table.innerHTML = "";
    const head = table.insertRow();
    ["step", "feed mm", "roll °", "bend °", "commanded °"].forEach((t) => {
      const th = document.createElement("th");
      th.textContent = t;
      head.appendChild(th);
    });
    w.steps.forEach((s, k) => {
      const row = table.insertRow();
      row.className = "step";
      [k + 1, s[0], s[1], s[2], s[3]].forEach((v) => {
        row.insertCell().textContent = typeof v === "number" ? String(v) : v;
      });
      row.addEventListener("click", () => setStep(k + 1));
    });
  }

  function setStep(k) {
    const w = KIT.wires[state.selected];
    state.step = Math.max(1, Math.min(k, w.steps.length));
    slider.value = String(state.step);
    Array.from(table.rows).forEach((r, i) => r.classList.toggle("now", i === state.step));
    const s = w.steps[state.step - 1];
    document.getElementById("stepinfo").textContent =
      "step " + state.step + " of " + w.steps.length + ": feed " + s[0] + " mm, roll " + s[1] +
      "°, bend " + s[2] + "°";
    body.dataset.step = String(state.step);
    drawFormed();
  }

  function select(i) {
    state.selected = i;
    body.dataset.selected = String(i + 1);
    if (i < 0) {
      info.textContent = KIT.title + ": " + KIT.wires.length + " wires; click one";
      table.innerHTML = "";
      slider.disabled = true;
      drawScene();
      drawFormed();
      return;
    }
    const w = KIT.wires[i];
    info.textContent = w.name + ": " + w.steps.length + " steps, " + w.bends + " bends, cut " +
      w.cut_mm + " mm";
    fillTable(w);
    slider.disabled = false;
    slider.min = "1";
    slider.max = String(w.steps.length);
    drawScene();
    setStep(w.steps.length);
  }

  function pick(x, y) {
    const project = projector(scene, sceneBox);
    let best = -1, bestD = 8;
    KIT.wires.forEach((w, i) => {
      const q = w.target.map(project);
      for (let k = 1; k < q.length; k++) {
        const d = segmentDistance(x, y, q[k - 1], q[k]);
        if (d < bestD) { bestD = d; best = i; }
      }
    });
    return best;
  }

  function segmentDistance(x, y, a, b) {
    const dx = b[0] - a[0], dy = b[1] - a[1];
    const len2 = dx * dx + dy * dy;
    const t = len2 > 0 ? Math.max(0, Math.min(1, ((x - a[0]) * dx + (y - a[1]) * dy) / len2)) : 0;
    return Math.hypot(x - a[0] - t * dx, y - a[1] - t * dy);
  }

  let drag = null;
  scene.addEventListener("pointerdown", (e) => {
    drag = { x: e.offsetX, y: e.offsetY, yaw: state.yaw, pitch: state.pitch, moved: false };
  });
  scene.addEventListener("pointermove", (e) => {
    if (!drag) return;
    const dx = e.offsetX - drag.x, dy = e.offsetY - drag.y;
    if (Math.abs(dx) + Math.abs(dy) > 3) drag.moved = true;
    state.yaw = drag.yaw + dx * 0.01;
    state.pitch = Math.max(-1.55, Math.min(1.55, drag.pitch + dy * 0.01));
    drawScene();
    drawFormed();
  });
  scene.addEventListener("pointerup", (e) => {
    if (drag && !drag.moved) select(pick(e.offsetX, e.offsetY));
    drag = null;
  });
  scene.addEventListener("wheel", (e) => {
    e.preventDefault();
    state.zoom = Math.max(0.2, Math.min(20, state.zoom * Math.exp(-e.deltaY * 0.001)));
    drawScene();
  }, { passive: false });
  slider.addEventListener("input", () => setStep(Number(slider.value)));
  document.getElementById("play").addEventListener("click", () => {
    if (state.selected < 0) return;
    let k = 1;
    const n = KIT.wires[state.selected].steps.length;
    const timer = setInterval(() => {
      setStep(k);
      k += 1;
      if (k > n) clearInterval(timer);
    }, 400);
  });

  body.dataset.wires = String(KIT.wires.length);
  window.wireartViewer = { wires: KIT.wires.length, select, setStep, errors };
  // `#wire=N&step=K` opens wire N (1-based) at step K: a link from the sheets, and the tests'
  // way in.
  const hash = new URLSearchParams(location.hash.slice(1));
  const n = Number(hash.get("wire") || 0);
  select(n >= 1 && n <= KIT.wires.length ? n - 1 : -1);
  if (n >= 1 && hash.get("step")) setStep(Number(hash.get("step")));
  body.dataset.ready = "1";
})();
