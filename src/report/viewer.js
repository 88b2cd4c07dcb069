// The report's 3-D model viewer: each `.viewer` element holds a canvas, an exercise selector, a
// caption and its scenes as JSON (src/report/scene.rs). Orthographic projection about the
// thorax's up axis and a horizontal axis: drag to turn, wheel to zoom. Drawn in the layer order
// of the SVG views (src/report/model_view.rs), whose colours it shares.
"use strict";
(function () {
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const cross = (a, b) => [
    a[1] * b[2] - a[2] * b[1],
    a[2] * b[0] - a[0] * b[2],
    a[0] * b[1] - a[1] * b[0],
  ];
  const scaled = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
  const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const unit = (a) => scaled(a, 1 / Math.hypot(a[0], a[1], a[2]));
  const PITCH_LIMIT = 1.45;

  // The convex hull of 2-D points (Andrew's monotone chain): a flat bone's shadow, as the SVG
  // views draw it (model_view.rs, convex_hull).
  function hull(points) {
    const p = points.slice().sort((a, b) => a[0] - b[0] || a[1] - b[1]);
    if (p.length < 3) return p;
    const turn = (o, a, b) => (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    const out = [];
    for (const pass of [p, p.slice().reverse()]) {
      const start = out.length;
      for (const q of pass) {
        while (out.length >= start + 2 && turn(out[out.length - 2], out[out.length - 1], q) <= 0) out.pop();
        out.push(q);
      }
      out.pop();
    }
    return out;
  }

  function Viewer(root) {
    const data = JSON.parse(root.querySelector("script[type='application/json']").textContent);
    const colours = data.colours;
    const canvas = root.querySelector("canvas");
    const select = root.querySelector("select");
    const caption = root.querySelector(".caption");
    // The self-test reads the canvas back after every step.
    const ctx = canvas.getContext("2d", { willReadFrequently: window.location.hash === "#selftest" });
    const state = { yaw: 0, pitch: 0, zoom: 1, exercise: 0 };
    data.exercises.forEach((e, k) => {
      const option = document.createElement("option");
      option.value = String(k);
      option.textContent = e.exercise;
      select.appendChild(option);
    });
    // One centre and scale for every exercise, so switching shows the motion.
    const all = [];
    for (const e of data.exercises) {
      for (const b of e.bones.concat(e.rest)) all.push(...b.points);
      for (const p of e.paths) all.push(...p.points);
      all.push(...e.contacts);
    }
    const centre = scaled(all.reduce(add, [0, 0, 0]), 1 / Math.max(all.length, 1));
    const radius = Math.max(1e-6, ...all.map((p) => Math.hypot(...sub(p, centre))));

    function camera() {
      const a = data.anatomy;
      const toward = add(
        scaled(add(scaled(a.anterior, Math.cos(state.yaw)), scaled(a.lateral, Math.sin(state.yaw))), Math.cos(state.pitch)),
        scaled(a.up, Math.sin(state.pitch)),
      );
      const right = unit(cross(a.up, toward));
      return { right, up: cross(toward, right) };
    }

    function draw() {
      const scene = data.exercises[state.exercise];
      const { right, up } = camera();
      const k = (state.zoom * 0.45 * Math.min(canvas.width, canvas.height)) / radius;
      const cx = canvas.width / 2;
      const cy = canvas.height / 2;
      const px = (p) => {
        const d = sub(p, centre);
        return [cx + k * dot(d, right), cy - k * dot(d, up)];
      };
      const line = (pts, colour, width, close) => {
        ctx.beginPath();
        pts.forEach((p, i) => {
          const [x, y] = px(p);
          if (i === 0) ctx.moveTo(x, y);
          else ctx.lineTo(x, y);
        });
        if (close) ctx.closePath();
        ctx.strokeStyle = colour;
        ctx.lineWidth = width;
        ctx.stroke();
      };
      ctx.fillStyle = "#ffffff";
      ctx.fillRect(0, 0, canvas.width, canvas.height);
      ctx.lineJoin = "round";
      ctx.lineCap = "round";
      for (const e of scene.ellipsoids) {
        // The shadow's matrix on (right, up) and its Cholesky factor.
        const s = e.shape;
        const sv = (v) => [dot(s[0], v), dot(s[1], v), dot(s[2], v)];
        const m11 = dot(right, sv(right));
        const m12 = dot(right, sv(up));
        const m22 = dot(up, sv(up));
        const l11 = Math.sqrt(m11);
        const l21 = m12 / l11;
        const l22 = Math.sqrt(Math.max(m22 - l21 * l21, 0));
        const [ex, ey] = px(e.center);
        ctx.beginPath();
        for (let t = 0; t <= 72; t++) {
          const a = (t * 2 * Math.PI) / 72;
          const x = ex + k * l11 * Math.cos(a);
          const y = ey - k * (l21 * Math.cos(a) + l22 * Math.sin(a));
          if (t === 0) ctx.moveTo(x, y);
          else ctx.lineTo(x, y);
        }
        ctx.fillStyle = "rgba(0, 0, 0, 0.06)";
        ctx.fill();
        ctx.setLineDash([4, 3]);
        ctx.strokeStyle = "#999999";
        ctx.lineWidth = 1;
        ctx.stroke();
        ctx.setLineDash([]);
      }
      const bone = (b, stroke, fill) => {
        if (b.shape === "polygon") {
          ctx.beginPath();
          hull(b.points.map(px)).forEach(([x, y], i) => {
            if (i === 0) ctx.moveTo(x, y);
            else ctx.lineTo(x, y);
          });
          ctx.closePath();
          ctx.fillStyle = fill;
          ctx.fill();
          ctx.strokeStyle = stroke;
          ctx.lineWidth = 1.5;
          ctx.stroke();
        } else {
          line(b.points, stroke, b.shape === "segment" ? colours.bone_width : 3, false);
        }
      };
      for (const b of scene.rest) bone(b, colours.rest, colours.rest_fill);
      for (const o of scene.obstacles) {
        ctx.strokeStyle = colours.obstacle;
        ctx.lineWidth = 0.8;
        if (o.kind === "cylinder") {
          const [ax, ay] = px(o.from);
          const [bx, by] = px(o.to);
          const len = Math.hypot(bx - ax, by - ay);
          const r = k * o.radius;
          ctx.beginPath();
          if (len < 1e-3 * Math.max(r, 1e-9)) {
            ctx.arc(ax, ay, r, 0, 2 * Math.PI);
          } else {
            const nx = (-(by - ay) / len) * r;
            const ny = ((bx - ax) / len) * r;
            ctx.moveTo(ax + nx, ay + ny);
            ctx.lineTo(bx + nx, by + ny);
            ctx.lineTo(bx - nx, by - ny);
            ctx.lineTo(ax - nx, ay - ny);
            ctx.closePath();
          }
          ctx.stroke();
        } else {
          const [x, y] = px(o.center);
          ctx.beginPath();
          ctx.arc(x, y, k * o.radius, 0, 2 * Math.PI);
          ctx.stroke();
        }
      }
      for (const b of scene.bones) bone(b, colours.bone, colours.bone_fill);
      for (const p of scene.paths) {
        const width = p.activation === null ? 1.5 : 0.75 + 3 * Math.min(Math.max(p.activation, 0), 1);
        line(p.points, p.active ? colours.active : colours.passive, width, false);
      }
      for (const c of scene.contacts) {
        const [x, y] = px(c);
        ctx.beginPath();
        ctx.arc(x, y, 3.5, 0, 2 * Math.PI);
        ctx.fillStyle = "#ffffff";
        ctx.fill();
        ctx.strokeStyle = colours.contact;
        ctx.lineWidth = 2;
        ctx.stroke();
      }
      caption.textContent = scene.exercise + ": " + scene.caption;
    }

    let drag = null;
    canvas.addEventListener("pointerdown", (ev) => {
      drag = { x: ev.clientX, y: ev.clientY };
      ev.preventDefault();
    });
    window.addEventListener("pointermove", (ev) => {
      if (!drag) return;
      state.yaw += (ev.clientX - drag.x) * 0.01;
      state.pitch = Math.min(PITCH_LIMIT, Math.max(-PITCH_LIMIT, state.pitch + (ev.clientY - drag.y) * 0.01));
      drag = { x: ev.clientX, y: ev.clientY };
      draw();
    });
    window.addEventListener("pointerup", () => {
      drag = null;
    });
    canvas.addEventListener(
      "wheel",
      (ev) => {
        ev.preventDefault();
        state.zoom = Math.min(10, Math.max(0.2, state.zoom * Math.exp(-ev.deltaY * 0.001)));
        draw();
      },
      { passive: false },
    );
    select.addEventListener("change", () => {
      state.exercise = Number(select.value);
      draw();
    });
    draw();
    return { canvas, select, draw };
  }

  const errors = [];
  window.addEventListener("error", (ev) => errors.push(String(ev.message)));
  const viewers = Array.from(document.querySelectorAll(".viewer")).map(Viewer);

  // The page's self-test (index.html#selftest): draws, drags, zooms and switches each viewer
  // with real events and records what changed on the canvas, for the report's browser test.
  if (window.location.hash === "#selftest") {
    const pixels = (c) => c.getContext("2d", { willReadFrequently: true }).getImageData(0, 0, c.width, c.height).data;
    const differing = (a, b) => {
      let n = 0;
      for (let i = 0; i < a.length; i += 4) {
        if (a[i] !== b[i] || a[i + 1] !== b[i + 1] || a[i + 2] !== b[i + 2]) n++;
      }
      return n;
    };
    const results = viewers.map((v) => {
      const c = v.canvas;
      const white = new Uint8ClampedArray(c.width * c.height * 4).fill(255);
      const first = pixels(c);
      const r = c.getBoundingClientRect();
      const at = (dx, dy) => ({ clientX: r.left + r.width / 2 + dx, clientY: r.top + r.height / 2 + dy, bubbles: true, pointerId: 1 });
      c.dispatchEvent(new PointerEvent("pointerdown", at(0, 0)));
      window.dispatchEvent(new PointerEvent("pointermove", at(60, 25)));
      window.dispatchEvent(new PointerEvent("pointerup", at(60, 25)));
      const dragged = pixels(c);
      c.dispatchEvent(new WheelEvent("wheel", { deltaY: -300, bubbles: true, cancelable: true }));
      const zoomed = pixels(c);
      let switched = zoomed;
      if (v.select.options.length > 1) {
        v.select.value = "1";
        v.select.dispatchEvent(new Event("change"));
        switched = pixels(c);
      }
      return {
        width: c.width,
        height: c.height,
        drawn: differing(first, white),
        dragged: differing(first, dragged),
        zoomed: differing(dragged, zoomed),
        switched: differing(zoomed, switched),
      };
    });
    const out = document.createElement("pre");
    out.id = "viewer-selftest";
    out.textContent = JSON.stringify({ viewers: results, errors });
    document.body.appendChild(out);
  }
})();
