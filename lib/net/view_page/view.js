/* morsim's live view page (doc/view.md, "The browser page").
 *
 * It speaks foxglove.websocket.v1 to the port it was loaded from, like
 * Foxglove does: /tf gives the robots (frames whose parent is "world") and
 * their components (frames whose parent is a robot), /scene the robots'
 * footprints and the passive objects, /morsim/clock the time bar; the
 * component channels of the selected robot fill the side panel and the
 * plot. Plain canvas 2-D drawing, no framework, nothing from the network
 * but this server.
 *
 * For tests and tools, window.morsimView has robots() (what the last frame
 * drew: name, world x/y/yaw, canvas pixel px/py, trail length), objects(),
 * select(name), selected(), clock(), record(topic), plot(topic, path),
 * plotted() and frames().
 */
(function () {
  "use strict";

  const SUBPROTOCOL = "foxglove.websocket.v1";
  const TRAIL_MAX = 2000;      /* points kept per robot trail */
  const TRAIL_STEP = 0.02;     /* metres moved before a trail point is added */
  const PLOT_SECONDS = 30;     /* simulated seconds the plot shows */
  const PANEL_MS = 200;        /* side panel refresh period */
  const ARRAY_SHOWN = 8;       /* array elements listed in the panel */

  const $ = (id) => document.getElementById(id);
  const map = $("map"), plotCanvas = $("plot");
  const decoder = new TextDecoder();

  let ws = null;
  let st = null;               /* everything one connection knows */
  let view = { auto: true, ox: 0, oy: 0, s: 40 }; /* world point at canvas centre, pixels per metre */
  let drawn = [];              /* what the last frame drew, for robots() */
  let frames = 0;
  let dirty = true;
  let panelDue = false;

  function freshState() {
    return {
      channels: new Map(),     /* channel id -> channel */
      byTopic: new Map(),      /* topic -> channel */
      subs: new Map(),         /* subscription id -> topic */
      subOf: new Map(),        /* topic -> subscription id */
      nextSub: 1,
      robots: new Map(),       /* name -> robot */
      parentOf: new Map(),     /* component frame -> robot name */
      shapes: new Map(),       /* robot name -> footprint from /scene */
      objects: new Map(),      /* passive object id -> drawable */
      records: new Map(),      /* topic -> {ns, rec} */
      clock: null,
      timeNs: null,
      selected: null,
      plot: null,              /* {topic, path, pts: [[t, v]]} */
    };
  }

  /* ------------------------------------------------------- protocol */

  function send(obj) {
    if (ws && ws.readyState === WebSocket.OPEN) ws.send(JSON.stringify(obj));
  }

  function subscribe(topic) {
    const ch = st.byTopic.get(topic);
    if (!ch || st.subOf.has(topic)) return;
    const id = st.nextSub++;
    st.subs.set(id, topic);
    st.subOf.set(topic, id);
    send({ op: "subscribe", subscriptions: [{ id: id, channelId: ch.id }] });
  }

  function unsubscribe(topic) {
    const id = st.subOf.get(topic);
    if (id === undefined) return;
    st.subOf.delete(topic);
    st.subs.delete(id);
    send({ op: "unsubscribe", subscriptionIds: [id] });
  }

  function connect() {
    st = freshState();
    setConn("connecting…", "");
    ws = new WebSocket("ws://" + location.host + "/", [SUBPROTOCOL]);
    ws.binaryType = "arraybuffer";
    ws.onopen = () => setConn("live", "ok");
    ws.onclose = () => {
      setConn("disconnected: retrying", "bad");
      ws = null;
      setTimeout(connect, 1000);
    };
    ws.onmessage = (ev) => {
      if (typeof ev.data === "string") onText(JSON.parse(ev.data));
      else onBinary(ev.data);
    };
  }

  function onText(m) {
    if (m.op === "advertise") {
      for (const ch of m.channels) {
        st.channels.set(ch.id, ch);
        st.byTopic.set(ch.topic, ch);
      }
      for (const t of ["/tf", "/scene", "/morsim/clock"]) subscribe(t);
      if (st.selected) selectRobot(st.selected);
      panelDue = true;
    } else if (m.op === "unadvertise") {
      for (const id of m.channelIds) {
        const ch = st.channels.get(id);
        if (!ch) continue;
        st.channels.delete(id);
        st.byTopic.delete(ch.topic);
        const sid = st.subOf.get(ch.topic);
        st.subOf.delete(ch.topic);
        st.subs.delete(sid);
      }
    }
  }

  function u64(dv, at) {
    return dv.getUint32(at, true) + dv.getUint32(at + 4, true) * 4294967296;
  }

  function onBinary(buf) {
    const dv = new DataView(buf);
    const op = dv.getUint8(0);
    if (op === 1 && buf.byteLength >= 13) {
      const topic = st.subs.get(dv.getUint32(1, true));
      if (topic === undefined) return;
      const ns = u64(dv, 5);
      let msg;
      try {
        msg = JSON.parse(decoder.decode(new Uint8Array(buf, 13)));
      } catch (e) {
        return;
      }
      onMessage(topic, ns, msg);
    } else if (op === 2 && buf.byteLength >= 9) {
      st.timeNs = u64(dv, 1);
    }
  }

  function onMessage(topic, ns, msg) {
    if (topic === "/tf") onTf(msg);
    else if (topic === "/scene") onScene(msg);
    else if (topic === "/morsim/clock") onClock(msg);
    else onRecord(topic, ns, msg);
  }

  /* ------------------------------------------------------ the world */

  function yawOf(q) {
    return Math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z));
  }

  function onTf(msg) {
    let added = false;
    for (const t of msg.transforms || []) {
      if (t.parent_frame_id === "world") {
        let r = st.robots.get(t.child_frame_id);
        if (!r) {
          r = { name: t.child_frame_id, x: 0, y: 0, z: 0, yaw: 0, trail: [] };
          st.robots.set(r.name, r);
          added = true;
        }
        r.x = t.translation.x;
        r.y = t.translation.y;
        r.z = t.translation.z;
        r.yaw = yawOf(t.rotation);
        const last = r.trail[r.trail.length - 1];
        if (!last || Math.hypot(last[0] - r.x, last[1] - r.y) >= TRAIL_STEP) {
          r.trail.push([r.x, r.y]);
          if (r.trail.length > TRAIL_MAX) r.trail.splice(0, r.trail.length - TRAIL_MAX);
        }
      } else if (!st.parentOf.has(t.child_frame_id)) {
        st.parentOf.set(t.child_frame_id, t.parent_frame_id);
        if (t.parent_frame_id === st.selected) subscribe(t.child_frame_id);
        added = true;
      }
    }
    if (added) {
      renderRobotList();
      panelDue = true;
    }
    dirty = true;
  }

  /* A SceneUpdate entity as something to draw from above: its primitive
   * (the first one), in world coordinates for passive objects or in the
   * robot's frame for robots (frame-locked). */
  function drawable(e) {
    const prim = (k) => (e[k] && e[k].length ? e[k][0] : null);
    let p, kind;
    if ((p = prim("cubes"))) kind = "box";
    else if ((p = prim("spheres"))) kind = "circle";
    else if ((p = prim("cylinders"))) kind = "circle";
    else if ((p = prim("triangles"))) kind = "mesh";
    else return null;
    const pos = p.pose.position, d = { kind: kind, x: pos.x, y: pos.y, yaw: yawOf(p.pose.orientation) };
    const c = p.color || { r: 0.6, g: 0.6, b: 0.6, a: 1 };
    d.color = "rgba(" + Math.round(c.r * 255) + "," + Math.round(c.g * 255) + "," +
      Math.round(c.b * 255) + "," + c.a + ")";
    if (kind === "mesh") {
      /* Triangles in the object's frame, projected on the ground once. */
      const path = new Path2D(), pts = p.points;
      let minx = Infinity, miny = Infinity, maxx = -Infinity, maxy = -Infinity;
      for (let i = 0; i + 2 < pts.length; i += 3) {
        path.moveTo(pts[i].x, pts[i].y);
        path.lineTo(pts[i + 1].x, pts[i + 1].y);
        path.lineTo(pts[i + 2].x, pts[i + 2].y);
        path.closePath();
        for (let k = 0; k < 3; k++) {
          minx = Math.min(minx, pts[i + k].x); maxx = Math.max(maxx, pts[i + k].x);
          miny = Math.min(miny, pts[i + k].y); maxy = Math.max(maxy, pts[i + k].y);
        }
      }
      d.path = path;
      d.sx = isFinite(minx) ? maxx - minx : 0;
      d.sy = isFinite(miny) ? maxy - miny : 0;
      d.cx = isFinite(minx) ? (minx + maxx) / 2 : 0;
      d.cy = isFinite(miny) ? (miny + maxy) / 2 : 0;
    } else {
      d.sx = p.size.x;
      d.sy = p.size.y;
      d.cx = 0;
      d.cy = 0;
    }
    return d;
  }

  function onScene(msg) {
    let added = false;
    for (const id of (msg.deletions || []).map((x) => x.id)) st.objects.delete(id);
    for (const e of msg.entities || []) {
      const d = drawable(e);
      if (!d) continue;
      if (e.frame_locked && e.frame_id === e.id) st.shapes.set(e.id, d);
      else {
        if (!st.objects.has(e.id)) added = true;
        d.id = e.id;
        st.objects.set(e.id, d);
      }
    }
    if (added && view.auto) fit();
    dirty = true;
  }

  function onClock(msg) {
    st.clock = msg;
    renderTimebar();
  }

  function onRecord(topic, ns, rec) {
    st.records.set(topic, { ns: ns, rec: rec });
    if (st.plot && st.plot.topic === topic) {
      const v = valueAt(rec, st.plot.path);
      if (typeof v === "number" && isFinite(v)) {
        const t = ns / 1e9;
        const pts = st.plot.pts;
        pts.push([t, v]);
        while (pts.length && pts[0][0] < t - PLOT_SECONDS) pts.shift();
        st.plot.dirty = true;
      }
    }
    panelDue = true;
  }

  /* -------------------------------------------------------- drawing */

  function canvasSize(c) {
    const dpr = window.devicePixelRatio || 1;
    const w = c.clientWidth, h = c.clientHeight;
    if (c.width !== Math.round(w * dpr) || c.height !== Math.round(h * dpr)) {
      c.width = Math.round(w * dpr);
      c.height = Math.round(h * dpr);
    }
    return { w: w, h: h, dpr: dpr };
  }

  function toScreen(x, y, sz) {
    return [sz.w / 2 + (x - view.ox) * view.s, sz.h / 2 - (y - view.oy) * view.s];
  }

  function toWorld(px, py, sz) {
    return [view.ox + (px - sz.w / 2) / view.s, view.oy - (py - sz.h / 2) / view.s];
  }

  /* Everything in view, with a margin; at least 6 m across. */
  function fit() {
    let minx = Infinity, miny = Infinity, maxx = -Infinity, maxy = -Infinity;
    const add = (x, y, r) => {
      minx = Math.min(minx, x - r); maxx = Math.max(maxx, x + r);
      miny = Math.min(miny, y - r); maxy = Math.max(maxy, y + r);
    };
    for (const r of st.robots.values()) add(r.x, r.y, 0.5);
    for (const o of st.objects.values()) add(o.x + o.cx, o.y + o.cy, Math.hypot(o.sx, o.sy) / 2);
    if (!isFinite(minx)) return;
    const sz = canvasSize(map);
    const wx = Math.max(maxx - minx, 6), wy = Math.max(maxy - miny, 6);
    view.ox = (minx + maxx) / 2;
    view.oy = (miny + maxy) / 2;
    view.s = Math.max(2, Math.min(400, 0.85 * Math.min(sz.w / wx, sz.h / wy)));
    dirty = true;
  }

  function gridStep() {
    const target = 80 / view.s; /* about 80 pixels between lines */
    const p = Math.pow(10, Math.floor(Math.log10(target)));
    for (const m of [1, 2, 5, 10]) if (m * p >= target) return m * p;
    return 10 * p;
  }

  function drawGround(g, sz) {
    const step = gridStep();
    const [x0, y1] = toWorld(0, 0, sz), [x1, y0] = toWorld(sz.w, sz.h, sz);
    g.lineWidth = 1;
    g.strokeStyle = "#d3d8cf";
    g.fillStyle = "#8a9088";
    g.font = "10px system-ui, sans-serif";
    g.beginPath();
    for (let x = Math.ceil(x0 / step) * step; x <= x1; x += step) {
      const [px] = toScreen(x, 0, sz);
      g.moveTo(Math.round(px) + 0.5, 0);
      g.lineTo(Math.round(px) + 0.5, sz.h);
    }
    for (let y = Math.ceil(y0 / step) * step; y <= y1; y += step) {
      const [, py] = toScreen(0, y, sz);
      g.moveTo(0, Math.round(py) + 0.5);
      g.lineTo(sz.w, Math.round(py) + 0.5);
    }
    g.stroke();
    for (let x = Math.ceil(x0 / step) * step; x <= x1; x += step) {
      const [px] = toScreen(x, 0, sz);
      g.fillText(+x.toFixed(6) + " m", px + 2, sz.h - 4);
    }
    /* the origin: x red, y green, 1 m each */
    const [ox, oy] = toScreen(0, 0, sz), [ax] = toScreen(1, 0, sz), [, ay] = toScreen(0, 1, sz);
    g.lineWidth = 2;
    g.strokeStyle = "#d04040";
    g.beginPath(); g.moveTo(ox, oy); g.lineTo(ax, oy); g.stroke();
    g.strokeStyle = "#3a9a3a";
    g.beginPath(); g.moveTo(ox, oy); g.lineTo(ox, ay); g.stroke();
  }

  function drawObject(g, sz, o) {
    const [px, py] = toScreen(o.x, o.y, sz);
    g.save();
    g.translate(px, py);
    g.rotate(-o.yaw);
    g.fillStyle = o.color;
    g.strokeStyle = "rgba(40,40,40,0.5)";
    g.lineWidth = 1;
    if (o.kind === "mesh") {
      g.scale(view.s, -view.s);
      g.fill(o.path);
    } else if (o.kind === "circle") {
      g.beginPath();
      g.arc(0, 0, Math.max(1, (o.sx / 2) * view.s), 0, 2 * Math.PI);
      g.fill();
      g.stroke();
    } else {
      const w = Math.max(1, o.sx * view.s), h = Math.max(1, o.sy * view.s);
      g.fillRect(-w / 2, -h / 2, w, h);
      g.strokeRect(-w / 2, -h / 2, w, h);
    }
    g.restore();
  }

  function drawTrail(g, sz, r) {
    if (r.trail.length < 2) return;
    g.strokeStyle = r.name === st.selected ? "rgba(47,111,219,0.8)" : "rgba(47,111,219,0.4)";
    g.lineWidth = 2;
    g.lineJoin = "round";
    g.beginPath();
    r.trail.forEach((p, i) => {
      const [px, py] = toScreen(p[0], p[1], sz);
      if (i) g.lineTo(px, py);
      else g.moveTo(px, py);
    });
    g.lineTo.apply(g, toScreen(r.x, r.y, sz));
    g.stroke();
  }

  function robotRadius(r) {
    const sh = st.shapes.get(r.name);
    const m = sh ? Math.hypot(sh.sx, sh.sy) / 2 : 0.35;
    return Math.max(8, m * view.s);
  }

  function drawRobot(g, sz, r) {
    const sh = st.shapes.get(r.name) || { kind: "box", sx: 0.6, sy: 0.4, x: 0, y: 0 };
    const [px, py] = toScreen(r.x, r.y, sz);
    const sel = r.name === st.selected;
    g.save();
    g.translate(px, py);
    g.rotate(-r.yaw);
    const w = Math.max(10, sh.sx * view.s), h = Math.max(7, (sh.kind === "circle" ? sh.sx : sh.sy) * view.s);
    g.translate(sh.x * view.s, -sh.y * view.s);
    g.fillStyle = sel ? "rgba(47,111,219,0.95)" : "rgba(51,115,230,0.75)";
    g.strokeStyle = sel ? "#0d2f6e" : "#1f3f80";
    g.lineWidth = sel ? 2.5 : 1.5;
    g.beginPath();
    if (sh.kind === "circle") g.arc(0, 0, w / 2, 0, 2 * Math.PI);
    else g.rect(-w / 2, -h / 2, w, h);
    g.fill();
    g.stroke();
    /* heading: an arrow from the centre along the robot's x axis */
    const L = Math.max(w / 2 + 8, 16);
    g.strokeStyle = "#fff";
    g.fillStyle = "#fff";
    g.lineWidth = 2;
    g.beginPath(); g.moveTo(0, 0); g.lineTo(L - 5, 0); g.stroke();
    g.beginPath(); g.moveTo(L, 0); g.lineTo(L - 7, -4); g.lineTo(L - 7, 4); g.closePath(); g.fill();
    g.strokeStyle = "#0d2f6e";
    g.lineWidth = 1;
    g.stroke();
    g.restore();
    g.font = (sel ? "bold " : "") + "12px system-ui, sans-serif";
    g.fillStyle = "#1d232b";
    g.strokeStyle = "rgba(255,255,255,0.85)";
    g.lineWidth = 3;
    const ly = py - robotRadius(r) - 6;
    g.strokeText(r.name, px + 4, ly);
    g.fillText(r.name, px + 4, ly);
  }

  function draw() {
    const sz = canvasSize(map);
    const g = map.getContext("2d");
    g.setTransform(sz.dpr, 0, 0, sz.dpr, 0, 0);
    g.clearRect(0, 0, sz.w, sz.h);
    if (view.auto && st.robots.size && !st.fitted) {
      fit();
      st.fitted = true;
    }
    drawGround(g, sz);
    for (const o of st.objects.values()) drawObject(g, sz, o);
    for (const r of st.robots.values()) drawTrail(g, sz, r);
    const out = [];
    for (const r of st.robots.values()) {
      drawRobot(g, sz, r);
      const [px, py] = toScreen(r.x, r.y, sz);
      out.push({ name: r.name, x: r.x, y: r.y, yaw: r.yaw, px: px, py: py, trail: r.trail.length });
    }
    drawn = out;
    frames++;
    map.dataset.robots = String(out.length);
    map.dataset.frames = String(frames);
  }

  /* ------------------------------------------------------ side panel */

  function renderRobotList() {
    const ul = $("robots");
    const names = Array.from(st.robots.keys()).sort();
    ul.textContent = "";
    for (const n of names) {
      const li = document.createElement("li");
      li.textContent = n;
      li.dataset.robot = n;
      if (n === st.selected) li.className = "selected";
      li.onclick = () => selectRobot(n);
      ul.appendChild(li);
    }
  }

  function componentsOf(name) {
    const out = [];
    for (const [c, p] of st.parentOf) if (p === name) out.push(c);
    return out.sort();
  }

  function selectRobot(name) {
    if (!st.robots.has(name)) return false;
    const prev = st.selected;
    if (prev && prev !== name) for (const c of componentsOf(prev)) unsubscribe(c);
    if (prev !== name && st.plot) st.plot = null;
    st.selected = name;
    for (const c of componentsOf(name)) subscribe(c);
    renderRobotList();
    panelDue = true;
    dirty = true;
    return true;
  }

  function valueAt(rec, path) {
    let v = rec;
    for (const k of path) {
      if (v === null || typeof v !== "object") return undefined;
      v = v[k];
    }
    return v;
  }

  function fmt(v) {
    if (typeof v === "number") {
      if (Number.isInteger(v)) return String(v);
      if (Math.abs(v) >= 1e5) return v.toFixed(3);
      return Math.abs(v) < 5e-5 ? "0.0000" : v.toFixed(4);
    }
    return JSON.stringify(v);
  }

  /* Rows [label, path, value] of a record, nested objects flattened. */
  function rows(v, path, label, out) {
    if (Array.isArray(v)) {
      if (!v.length) out.push([label, path, "[]"]);
      v.slice(0, ARRAY_SHOWN).forEach((e, i) => rows(e, path.concat(i), label + "[" + i + "]", out));
      if (v.length > ARRAY_SHOWN) out.push([label + "[…]", null, "(" + v.length + " in all)"]);
    } else if (v !== null && typeof v === "object") {
      const keys = Object.keys(v);
      if (!keys.length) out.push([label, path, "{}"]);
      for (const k of keys) rows(v[k], path.concat(k), label ? label + "." + k : k, out);
    } else out.push([label, path, v]);
    return out;
  }

  /* The panel's layout (the selected robot, its components, their fields)
   * is rebuilt when it changes; otherwise only the values are updated, so a
   * number stays clickable while it changes. */
  let panelKey = "", panelCells = [];

  function cellClass(c, path, value) {
    if (typeof value !== "number" || !path) return "";
    const on = st.plot && st.plot.topic === c && JSON.stringify(st.plot.path) === JSON.stringify(path);
    return on ? "num plotted" : "num";
  }

  function cellText(path, value) {
    return typeof value === "string" && path === null ? value : fmt(value);
  }

  function renderPanel() {
    panelDue = false;
    const name = st.selected;
    const comps = name ? componentsOf(name) : [];
    const layout = comps.map((c) => {
      const got = st.records.get(c);
      return { c: c, ch: st.byTopic.get(c), rows: got ? rows(got.rec, [], "", []) : null };
    });
    const key = JSON.stringify([name, layout.map((l) => [l.c, !!l.ch, l.rows && l.rows.map((r) => r[0])])]);
    if (key === panelKey) {
      let i = 0;
      for (const l of layout)
        for (const [, path, value] of l.rows || []) {
          const td = panelCells[i++];
          td.textContent = cellText(path, value);
          td.className = cellClass(l.c, path, value);
        }
      return;
    }
    panelKey = key;
    panelCells = [];
    const box = $("components");
    $("sel-title").textContent = name ? name : "No robot selected";
    box.textContent = "";
    for (const l of layout) {
      const c = l.c;
      const div = document.createElement("div");
      div.className = "comp";
      div.dataset.component = c;
      const head = document.createElement("div");
      head.className = "name";
      head.textContent = c;
      const small = document.createElement("small");
      small.textContent = l.ch ? l.ch.schemaName : "not streamed";
      head.appendChild(small);
      div.appendChild(head);
      if (!l.rows) {
        const none = document.createElement("div");
        none.className = "none";
        none.textContent = l.ch ? "no record yet" : "no stream";
        div.appendChild(none);
      } else {
        const table = document.createElement("table");
        for (const [label, path, value] of l.rows) {
          const tr = table.insertRow();
          tr.insertCell().textContent = label;
          const td = tr.insertCell();
          td.textContent = cellText(path, value);
          td.dataset.field = label;
          td.className = cellClass(c, path, value);
          if (path) {
            td.title = "plot " + c + " " + label;
            td.onclick = () => {
              const got = st.records.get(c);
              if (got && typeof valueAt(got.rec, path) === "number") startPlot(c, path, label);
            };
          }
          panelCells.push(td);
        }
        div.appendChild(table);
      }
      box.appendChild(div);
    }
  }

  function startPlot(topic, path, label) {
    st.plot = { topic: topic, path: path, label: label || path.join("."), pts: [], dirty: true };
    const got = st.records.get(topic);
    if (got) {
      const v = valueAt(got.rec, path);
      if (typeof v === "number") st.plot.pts.push([got.ns / 1e9, v]);
    }
    panelDue = true;
  }

  function drawPlot() {
    const box = $("plot-box"), p = st.plot;
    box.hidden = !p;
    if (!p || !p.dirty) return;
    p.dirty = false;
    $("plot-title").textContent = p.topic + " · " + p.label;
    const sz = canvasSize(plotCanvas);
    const g = plotCanvas.getContext("2d");
    g.setTransform(sz.dpr, 0, 0, sz.dpr, 0, 0);
    g.clearRect(0, 0, sz.w, sz.h);
    if (!p.pts.length) return;
    /* fills from the left, then scrolls */
    const t1 = p.pts[p.pts.length - 1][0], t0 = Math.max(p.pts[0][0], t1 - PLOT_SECONDS);
    let lo = Infinity, hi = -Infinity;
    for (const [, v] of p.pts) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    if (hi - lo < 1e-9) { lo -= 0.5; hi += 0.5; }
    const pad = (hi - lo) * 0.08;
    lo -= pad; hi += pad;
    const L = 52, R = 6, T = 6, B = 16;
    const X = (t) => L + ((t - t0) / PLOT_SECONDS) * (sz.w - L - R);
    const Y = (v) => T + (1 - (v - lo) / (hi - lo)) * (sz.h - T - B);
    g.strokeStyle = "#e3e6ea";
    g.fillStyle = "#6b7480";
    g.font = "10px system-ui, sans-serif";
    g.lineWidth = 1;
    for (let i = 0; i <= 4; i++) {
      const v = lo + ((hi - lo) * i) / 4, y = Y(v);
      g.beginPath(); g.moveTo(L, y); g.lineTo(sz.w - R, y); g.stroke();
      g.fillText(fmt(+v.toPrecision(4)), 2, y + 3);
    }
    g.fillText("last " + PLOT_SECONDS + " s of simulated time", L, sz.h - 3);
    g.strokeStyle = "#2f6fdb";
    g.lineWidth = 1.5;
    g.beginPath();
    p.pts.forEach(([t, v], i) => (i ? g.lineTo(X(t), Y(v)) : g.moveTo(X(t), Y(v))));
    g.stroke();
  }

  /* -------------------------------------------------------- time bar */

  function setConn(text, cls) {
    const el = $("conn");
    el.textContent = text;
    el.className = "cell " + cls;
  }

  function renderTimebar() {
    const c = st.clock;
    if (!c) return;
    const elapsed = c.tick_rate > 0 ? c.ticks / c.tick_rate : 0;
    const t = $("sim-time");
    t.textContent = elapsed.toFixed(3) + " s";
    t.parentNode.title = "simulated time: " + c.sim_time.toFixed(3) + " s (tick " + c.ticks + " at " +
      c.tick_rate + " Hz)";
    t.dataset.ticks = String(c.ticks);
    t.dataset.simTime = String(c.sim_time);
    $("rtf").textContent = c.real_time_factor.toFixed(2) + "×";
    $("mode").textContent = c.mode + (c.time_scale !== 1 ? " ×" + c.time_scale : "");
    const gt = $("gating");
    gt.textContent = c.gating ? (c.waiting ? "lockstep: waiting for a client" : "lockstep: gating")
      : "free-running";
    gt.className = "cell" + (c.gating ? " on" : "") + (c.waiting ? " waiting" : "");
    gt.dataset.gating = String(c.gating);
  }

  /* ------------------------------------------------------ interaction */

  let drag = null;
  map.addEventListener("mousedown", (e) => {
    drag = { x: e.offsetX, y: e.offsetY, ox: view.ox, oy: view.oy, moved: false };
  });
  window.addEventListener("mousemove", (e) => {
    if (!drag) return;
    const r = map.getBoundingClientRect();
    const dx = e.clientX - r.left - drag.x, dy = e.clientY - r.top - drag.y;
    if (Math.abs(dx) + Math.abs(dy) > 3) drag.moved = true;
    if (!drag.moved) return;
    view.auto = false;
    view.ox = drag.ox - dx / view.s;
    view.oy = drag.oy + dy / view.s;
    dirty = true;
  });
  window.addEventListener("mouseup", (e) => {
    const d = drag;
    drag = null;
    if (!d || d.moved || e.target !== map) return;
    /* a click: the nearest robot under the pointer */
    let best = null, bestD = Infinity;
    for (const r of drawn) {
      const dist = Math.hypot(r.px - e.offsetX, r.py - e.offsetY);
      const rr = st.robots.get(r.name);
      if (rr && dist <= robotRadius(rr) + 4 && dist < bestD) { best = r.name; bestD = dist; }
    }
    if (best) selectRobot(best);
  });
  map.addEventListener("wheel", (e) => {
    e.preventDefault();
    const sz = canvasSize(map);
    const [wx, wy] = toWorld(e.offsetX, e.offsetY, sz);
    view.s = Math.max(1, Math.min(2000, view.s * Math.exp(-e.deltaY * 0.0015)));
    view.ox = wx - (e.offsetX - sz.w / 2) / view.s;
    view.oy = wy + (e.offsetY - sz.h / 2) / view.s;
    view.auto = false;
    dirty = true;
  }, { passive: false });
  map.addEventListener("dblclick", () => {
    view.auto = true;
    fit();
  });
  window.addEventListener("resize", () => { dirty = true; });

  /* ----------------------------------------------------------- loop */

  let lastPanel = 0;
  function frame(now) {
    if (dirty) {
      dirty = false;
      draw();
    }
    if (panelDue && now - lastPanel >= PANEL_MS) {
      lastPanel = now;
      renderPanel();
    }
    drawPlot();
    requestAnimationFrame(frame);
  }

  window.morsimView = {
    robots: () => drawn.map((r) => Object.assign({}, r)),
    select: (name) => selectRobot(name),
    selected: () => st.selected,
    clock: () => (st.clock ? Object.assign({}, st.clock) : null),
    record: (topic) => (st.records.has(topic) ? st.records.get(topic).rec : null),
    objects: () => Array.from(st.objects.keys()),
    plot: (topic, path) => startPlot(topic, path, path.join(".")),
    plotted: () => (st.plot ? { topic: st.plot.topic, path: st.plot.path.slice(), points: st.plot.pts.length } : null),
    frames: () => frames,
  };

  connect();
  requestAnimationFrame(frame);
})();
