// samfov operator page: camera streams, live state, yaw timeline, and the operator's input
// (keyboard and the Gamepad API) posted to /api/input at 20 Hz. No external resources.
"use strict";

(function () {
  const AXES = ["left_x", "left_y", "right_x", "right_y", "trigger_left", "trigger_right"];
  const BUTTONS = ["deadman", "take_yaw", "autonomy", "cycle_frame"];
  const TRIGGERS = new Set(["trigger_left", "trigger_right"]);
  const POST_PERIOD_MS = 50;    // 20 Hz, also when idle: a heartbeat, so a closed tab goes stale
  const STATE_PERIOD_MS = 200;  // 5 Hz
  const STREAM_RETRY_MS = 2000;
  const PAD_DEADZONE = 0.05;

  // What tests and the console can inspect.
  const status = {
    posts_ok: 0, posts_failed: 0, last_post_error: "", states_ok: 0, states_failed: 0,
    last_input: null, stream_loads: { cam0: 0, cam1: 0 }, stream_errors: { cam0: 0, cam1: 0 },
  };
  window.samfovOperator = status;

  const $ = (id) => document.getElementById(id);
  const el = (tag, cls, text) => {
    const e = document.createElement(tag);
    if (cls) e.className = cls;
    if (text !== undefined) e.textContent = text;
    return e;
  };

  // ---- camera streams ---------------------------------------------------------------------
  function startStream(name) {
    const img = $(name);
    const label = $(name + "status");
    const connect = () => {
      img.src = img.dataset.src + "?t=" + Date.now();
    };
    img.addEventListener("load", () => {
      status.stream_loads[name] += 1;
      label.textContent = "live";
      label.className = "muted";
    });
    img.addEventListener("error", () => {
      status.stream_errors[name] += 1;
      label.textContent = "no signal, retrying";
      label.className = "badge bad";
      setTimeout(connect, STREAM_RETRY_MS);
    });
    connect();
  }

  // ---- live state -------------------------------------------------------------------------
  function formatNumber(x) {
    if (Number.isInteger(x)) return String(x);
    const a = Math.abs(x);
    if (a !== 0 && (a < 1e-3 || a >= 1e6)) return x.toExponential(3);
    return x.toFixed(a >= 100 ? 1 : a >= 10 ? 2 : 3);
  }

  function isAlarm(path, value) {
    if (path === "input.status") return value !== "ok";
    if (path === "input.deadman") return value === false;
    return false;
  }

  // Any JSON as nested tables; arrays of numbers inline, long arrays summarised.
  function renderValue(value, path) {
    if (value !== null && typeof value === "object" && !Array.isArray(value)) {
      const table = el("table");
      for (const key of Object.keys(value)) {
        if (path === "" && key === "yaw_timeline") continue;  // drawn on the canvas
        const sub = path ? path + "." + key : key;
        const row = el("tr");
        row.appendChild(el("td", "k", key));
        const child = value[key];
        if (child !== null && typeof child === "object" && !Array.isArray(child)) {
          const td = el("td");
          td.appendChild(renderValue(child, sub));
          row.appendChild(td);
        } else {
          row.appendChild(renderLeaf(child, sub));
        }
        table.appendChild(row);
      }
      return table;
    }
    return renderLeaf(value, path);
  }

  function renderLeaf(value, path) {
    let text;
    let cls = "v";
    if (typeof value === "number") {
      text = formatNumber(value);
    } else if (typeof value === "boolean") {
      text = value ? "yes" : "no";
      cls += value ? " true" : " false";
    } else if (Array.isArray(value)) {
      if (value.length <= 8 && value.every((x) => typeof x === "number")) {
        text = "[" + value.map(formatNumber).join(", ") + "]";
      } else {
        text = "(" + value.length + " items)";
      }
    } else if (value === null) {
      text = "–";
    } else {
      text = String(value);
    }
    if (isAlarm(path, value)) cls += " alarm-cell";
    const td = el("td", cls, text);
    td.dataset.path = path;
    return td;
  }

  function setBadge(id, text, level) {
    const b = $(id);
    b.textContent = text;
    b.className = "badge" + (level ? " " + level : "");
  }

  function showState(s) {
    const input = s.input || {};
    setBadge("mission", "mission: " + (s.mission_state ?? "–"),
      s.mission_state === "failed" ? "bad" : s.mission_state === "done" ? "ok" : "");
    setBadge("control", "control: " + (s.control ?? "–"), s.control === "autonomy" ? "warn" : "");
    setBadge("yawsrc", "yaw: " + (s.yaw_source ?? "–"), s.yaw_source === "operator" ? "warn" : "");
    setBadge("frame", "frame: " + (s.twist_frame ?? "–"));
    setBadge("inputstatus", "input: " + (input.status ?? "–") + (input.source ? " (" + input.source + ")" : ""),
      input.status === "ok" ? "ok" : input.status ? "bad" : "");
    setBadge("deadman", "deadman: " + (input.deadman === true ? "held" : input.deadman === false ? "released" : "–"),
      input.deadman === true ? "ok" : input.deadman === false ? "warn" : "");
    setBadge("clock", "t = " + (typeof s.t === "number" ? s.t.toFixed(2) + " s" : "–") +
      (s.realtime === false ? " (not real time)" : ""), s.realtime === false ? "warn" : "");

    const alarm = $("alarm");
    if (input.status && input.status !== "ok") {
      alarm.textContent = "INPUT " + String(input.status).toUpperCase() + ": the tool is stopping and holds";
      alarm.className = "alarm";
    } else if (input.deadman === false) {
      alarm.textContent = "DEADMAN RELEASED: hold Space (or the right shoulder) to move";
      alarm.className = "alarm warn";
    } else {
      alarm.className = "alarm hidden";
    }

    const box = $("state");
    box.replaceChildren(renderValue(s, ""));
    drawTimeline(Array.isArray(s.yaw_timeline) ? s.yaw_timeline : []);
  }

  let lastStateAt = 0;
  async function pollState() {
    try {
      const r = await fetch("/api/state", { cache: "no-store" });
      if (r.status === 503) {
        setBadge("link", "server up, no state yet", "warn");
      } else if (!r.ok) {
        throw new Error("HTTP " + r.status);
      } else {
        showState(await r.json());
        status.states_ok += 1;
        lastStateAt = performance.now();
        setBadge("link", "connected", "ok");
      }
    } catch (e) {
      status.states_failed += 1;
      setBadge("link", "server unreachable", "bad");
    }
    const age = lastStateAt ? (performance.now() - lastStateAt) / 1000 : null;
    $("stateage").textContent = age === null ? "" : age > 1 ? "stale: " + age.toFixed(1) + " s old" : "";
    setTimeout(pollState, STATE_PERIOD_MS);
  }

  // ---- yaw timeline -----------------------------------------------------------------------
  function drawTimeline(points) {
    const canvas = $("timeline");
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(100, Math.round(canvas.clientWidth * dpr));
    const h = Math.max(60, Math.round(canvas.clientHeight * dpr));
    if (canvas.width !== w || canvas.height !== h) {
      canvas.width = w;
      canvas.height = h;
    }
    const g = canvas.getContext("2d");
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    const W = w / dpr, H = h / dpr;
    g.clearRect(0, 0, W, H);
    const css = getComputedStyle(document.documentElement);
    const pts = points.filter((p) => Array.isArray(p) && p.length >= 3 && p.every(Number.isFinite));
    g.font = "11px sans-serif";
    g.fillStyle = css.getPropertyValue("--muted");
    if (pts.length < 2) {
      g.fillText("no yaw timeline yet", 10, H / 2);
      return;
    }
    let t0 = pts[0][0], t1 = pts[pts.length - 1][0];
    if (t1 <= t0) t1 = t0 + 1;
    let lo = Infinity, hi = -Infinity;
    for (const p of pts) { lo = Math.min(lo, p[1], p[2]); hi = Math.max(hi, p[1], p[2]); }
    const pad = Math.max(2, 0.1 * (hi - lo));
    lo -= pad; hi += pad;
    const L = 44, R = 8, T = 8, B = 18;
    const x = (t) => L + (t - t0) / (t1 - t0) * (W - L - R);
    const y = (v) => T + (hi - v) / (hi - lo) * (H - T - B);
    g.strokeStyle = css.getPropertyValue("--line");
    g.lineWidth = 1;
    for (let i = 0; i <= 4; ++i) {
      const v = lo + (hi - lo) * i / 4;
      g.beginPath(); g.moveTo(L, y(v)); g.lineTo(W - R, y(v)); g.stroke();
      g.fillText(v.toFixed(1) + "°", 2, y(v) + 4);
    }
    g.fillText(t0.toFixed(1) + " s", L, H - 4);
    g.fillText(t1.toFixed(1) + " s", W - R - 40, H - 4);
    const line = (k, color, dash) => {
      g.strokeStyle = color;
      g.setLineDash(dash);
      g.lineWidth = 2;
      g.beginPath();
      pts.forEach((p, i) => (i ? g.lineTo(x(p[0]), y(p[k])) : g.moveTo(x(p[0]), y(p[k]))));
      g.stroke();
      g.setLineDash([]);
    };
    line(2, css.getPropertyValue("--target"), [6, 4]);
    line(1, css.getPropertyValue("--accent"), []);
  }

  // ---- input: keyboard and gamepad ----------------------------------------------------------
  const KEYS = {
    KeyW: ["left_y", 1], KeyS: ["left_y", -1], KeyA: ["left_x", -1], KeyD: ["left_x", 1],
    KeyR: ["trigger_right", 1], KeyF: ["trigger_left", 1],
    ArrowUp: ["right_y", 1], ArrowDown: ["right_y", -1],
    ArrowLeft: ["right_x", -1], ArrowRight: ["right_x", 1],
    Space: ["deadman"], KeyY: ["take_yaw"], Enter: ["autonomy"], NumpadEnter: ["autonomy"],
    KeyC: ["cycle_frame"],
  };
  const held = new Set();     // keys down now
  const tapped = new Set();   // keys pressed since the last post: a short tap is never lost

  window.addEventListener("keydown", (e) => {
    if (!(e.code in KEYS) || e.ctrlKey || e.altKey || e.metaKey) return;
    e.preventDefault();
    held.add(e.code);
    tapped.add(e.code);
  });
  window.addEventListener("keyup", (e) => {
    if (!(e.code in KEYS)) return;
    e.preventDefault();
    held.delete(e.code);
  });
  // A key released while the page had no focus sends no keyup: release everything instead.
  const releaseAll = () => held.clear();
  window.addEventListener("blur", releaseAll);
  document.addEventListener("visibilitychange", () => { if (document.hidden) releaseAll(); });

  function keyboardInput() {
    const axes = Object.fromEntries(AXES.map((a) => [a, 0]));
    const buttons = Object.fromEntries(BUTTONS.map((b) => [b, false]));
    for (const code of new Set([...held, ...tapped])) {
      const [name, sign] = KEYS[code];
      if (sign === undefined) buttons[name] = true;
      else axes[name] += sign;
    }
    for (const a of AXES) axes[a] = clampAxis(a, axes[a]);
    return { axes, buttons };
  }

  function clampAxis(name, v) {
    if (!Number.isFinite(v)) return 0;
    return Math.min(1, Math.max(TRIGGERS.has(name) ? 0 : -1, v));
  }

  function dead(v) { return Math.abs(v) < PAD_DEADZONE ? 0 : v; }

  // The first connected pad; standard mapping, the same meaning as the SDL mapping.
  function gamepadInput() {
    const pads = navigator.getGamepads ? Array.from(navigator.getGamepads()) : [];
    const pad = pads.find((p) => p && p.connected);
    if (!pad) {
      $("padstatus").textContent = "no gamepad (press a button on it to connect)";
      return null;
    }
    $("padstatus").textContent = "gamepad: " + pad.id + (pad.mapping === "standard" ? "" : " (not standard mapping)");
    const ax = (i) => (i < pad.axes.length ? dead(pad.axes[i]) : 0);
    const btn = (i) => (i < pad.buttons.length ? pad.buttons[i] : { pressed: false, value: 0 });
    return {
      axes: {
        left_x: clampAxis("left_x", ax(0)), left_y: clampAxis("left_y", -ax(1)),
        right_x: clampAxis("right_x", ax(2)), right_y: clampAxis("right_y", -ax(3)),
        trigger_left: clampAxis("trigger_left", btn(6).value),
        trigger_right: clampAxis("trigger_right", btn(7).value),
      },
      buttons: {
        deadman: btn(5).pressed, take_yaw: btn(3).pressed, autonomy: btn(0).pressed,
        cycle_frame: btn(8).pressed,
      },
    };
  }

  // Keyboard and pad together: the larger deflection per axis, buttons OR-ed.
  function currentInput() {
    const k = keyboardInput();
    const p = gamepadInput();
    if (!p) return { input: k, source: held.size || tapped.size ? "keyboard" : "idle" };
    for (const a of AXES) if (Math.abs(p.axes[a]) > Math.abs(k.axes[a])) k.axes[a] = p.axes[a];
    for (const b of BUTTONS) k.buttons[b] = k.buttons[b] || p.buttons[b];
    return { input: k, source: "keyboard + gamepad" };
  }

  const panel = {};
  function buildInputPanel() {
    const box = $("inputpanel");
    for (const a of AXES) {
      box.appendChild(el("span", "muted", a));
      const bar = el("div", "bar");
      const fill = el("div", "fill");
      bar.appendChild(fill);
      if (!TRIGGERS.has(a)) bar.appendChild(el("div", "mid"));
      box.appendChild(bar);
      const num = el("span", "num", "0.00");
      num.dataset.axis = a;
      box.appendChild(num);
      panel[a] = { fill, num };
    }
    const buttons = el("div", "buttons");
    for (const b of BUTTONS) {
      const e = el("span", "btn", b);
      e.dataset.button = b;
      buttons.appendChild(e);
      panel[b] = e;
    }
    box.appendChild(buttons);
  }

  function showInput(input) {
    for (const a of AXES) {
      const v = input.axes[a];
      const { fill, num } = panel[a];
      if (TRIGGERS.has(a)) {
        fill.style.left = "0%";
        fill.style.width = 100 * v + "%";
      } else {
        fill.style.left = 50 + Math.min(0, v) * 50 + "%";
        fill.style.width = Math.abs(v) * 50 + "%";
      }
      num.textContent = v.toFixed(2);
    }
    for (const b of BUTTONS) panel[b].className = "btn" + (input.buttons[b] ? " on" : "");
  }

  let posting = false;
  async function postInput() {
    if (posting) return;  // the previous one is still out: never pile up requests
    const { input, source } = currentInput();
    tapped.clear();
    status.last_input = input;
    showInput(input);
    posting = true;
    try {
      const r = await fetch("/api/input", {
        method: "POST", headers: { "Content-Type": "application/json" },
        body: JSON.stringify(input), cache: "no-store",
      });
      if (!r.ok) throw new Error("HTTP " + r.status + ": " + (await r.text()).trim());
      status.posts_ok += 1;
      $("sendstatus").textContent = "sending at 20 Hz · " + source;
      $("sendstatus").className = "muted";
    } catch (e) {
      status.posts_failed += 1;
      status.last_post_error = String(e.message || e);
      $("sendstatus").textContent = "not delivered: " + status.last_post_error;
      $("sendstatus").className = "badge bad";
    } finally {
      posting = false;
    }
  }

  window.addEventListener("gamepadconnected", () => gamepadInput());
  window.addEventListener("gamepaddisconnected", () => gamepadInput());

  document.addEventListener("DOMContentLoaded", () => {
    buildInputPanel();
    startStream("cam0");
    startStream("cam1");
    drawTimeline([]);
    pollState();
    setInterval(postInput, POST_PERIOD_MS);
  });
})();
