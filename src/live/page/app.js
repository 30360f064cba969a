/* The live page: takes the seat on the person's act, draws the rows the server streams (/events), confirms the grasp (/grasp). */
'use strict';
(function () {
  // A row, as the server formats it: [k, x, y, inside, cs, us, cr, h, mode, q0, q1, q2, shape].
  const K = 0, X = 1, Y = 2, INSIDE = 3, CS = 4, US = 5, CR = 6, H = 7, MODE = 8, Q = 9, SHAPE = 12, DIR = 13;
  const MODES = ['explore', 'home_grasp', 'home_anticipation'];
  const STRIP_S = 10; // s of US and CR in the strip chart
  const FADE_EVERY = 50, FADE = 0.02; // the trail's fading (paint())
  const WARN_MS = 400; // the grasp the robot feels may lag the person's by this much before the page warns

  const $ = (id) => document.getElementById(id);
  const table = $('table'), strip = $('strip'), slider = $('intensity');
  const trail = document.createElement('canvas'); // the painted stroke so far, redrawn only on resize
  let scene = null, view = null, painted = 0, fading = true;
  const rows = [];
  let done = false, live = false, source = null, seat = 'none'; // seat: none | asking | yours | tab | taken
  const held = { key: false, pointer: false, button: false };
  // The person's push (issue #23, felt through the skin with teacher.push): degrees from the workspace's +x, or
  // null. Drag from the pen while holding the pointer, or the arrow keys while holding space.
  let push = null;
  let drag = null; // the last drag's pen and pointer on the table (metres), for the tests
  const arrows = {};
  let beatMs = 50; // how often a held grasp is confirmed (the server's hello says)
  let acked = 0;   // the last grasp the server acknowledged
  let logged = 0;  // the last grasp value in the log
  let want = 0;    // what the person is doing now
  let inflight = 0;
  let mismatchSince = null;
  let lastRowAt = 0; // page clock (ms) of the last batch of rows
  const STALE_MS = 500; // no row for this long while the run goes on: the page no longer knows the robot's grasp
  const log = []; // grasp changes as the run applied them: {g, k (first iteration), t (ms, page clock), why}

  // One id per tab, kept across a reload of that tab (sessionStorage), new in a new tab.
  const tab = (function () {
    let t = null;
    try { t = sessionStorage.getItem('dp_tab'); } catch (e) { t = null; }
    if (!t || !/^[0-9a-f]{16}$/.test(t)) {
      const b = new Uint8Array(8);
      crypto.getRandomValues(b);
      t = Array.from(b, (x) => x.toString(16).padStart(2, '0')).join('');
      try { sessionStorage.setItem('dp_tab', t); } catch (e) { /* a page without storage gets a new id per load */ }
    }
    return t;
  })();

  function status(text, cls) {
    $('status').textContent = text;
    $('conn').className = 'conn ' + (cls || '');
  }

  function showSeat(text, button) {
    $('seat-text').textContent = text;
    $('take').hidden = !button;
    $('seat').querySelector('.small').hidden = !button;
    $('seat').hidden = false;
  }

  // ---- the seat: taken by the person's act (button, space bar, a press on the table), never by loading the page
  function askSeat(resume) {
    if (seat === 'asking' || seat === 'yours' || done) return;
    seat = 'asking';
    fetch('/seat?tab=' + tab + (resume ? '&resume=1' : ''), { method: 'POST', body: '' })
      .then((r) => r.json().then((j) => ({ ok: r.ok, j: j })))
      .then(({ ok, j }) => {
        if (ok) {
          seat = 'yours';
          $('seat').hidden = true;
          connect();
        } else if (j.seat === 'tab') {
          seat = 'tab';
          status('open in another tab', 'lost');
          showSeat('This run is already open in another tab of this browser: teach it there. ' +
                   'To teach from this tab instead, close the other one first.', true);
        } else if (j.seat === 'taken') {
          seat = 'taken';
          status('someone else is teaching', 'lost');
          showSeat('Someone else is teaching this run: a live run has one teacher at a time. ' +
                   'The seat frees itself a few seconds after their page closes.', true);
        } else {
          seat = 'none';
          status('waiting for a teacher');
          showSeat('This run is waiting for its teacher.', true);
        }
      })
      .catch(() => {
        seat = 'none';
        status('the server does not answer', 'lost');
        showSeat('The server does not answer. Try again in a moment.', true);
      });
  }
  $('take').addEventListener('click', () => askSeat(false));

  // ---- the grasp: sent on every change and confirmed every beat while held; the server lets go without it
  function intended() { return held.key || held.pointer || held.button ? Number(slider.value) : 0; }

  function send(g) {
    if (!live || inflight >= 4) return; // a slow answer does not hold up the next beats
    inflight++;
    const t = performance.now();
    const ctl = new AbortController();
    const timer = setTimeout(() => ctl.abort(), 1000); // late is still useful: the beats go on meanwhile
    const body = g > 0 && push !== null ? g + ' ' + push.toFixed(1) : String(g);
    fetch('/grasp?tab=' + tab, { method: 'POST', body: body, signal: ctl.signal })
      .then((r) => (r.ok ? r.json() : Promise.reject(new Error('HTTP ' + r.status))))
      .then((j) => {
        // Logged when the run's grasp changes with it: the person's new value (press), or the same value
        // again after the server had let go of it (regrasp: a confirmation came later than the hold).
        if (g !== logged) log.push({ g: g, k: j.k, t: t, why: 'press' });
        else if (j.changed) log.push({ g: g, k: j.k, t: t, why: 'regrasp' });
        logged = g;
        acked = g;
      })
      .catch(() => { /* retried at the next beat (a release is sent until acknowledged) */ })
      .finally(() => { clearTimeout(timer); inflight--; });
  }

  function grasp() {
    want = intended();
    const el = $('grasp');
    el.textContent = want > 0 ? 'you: grasping ' + want.toFixed(2) : 'you: not grasping';
    el.className = want > 0 ? 'grasp on' : 'grasp';
    el.style.background = want > 0 && scene ? scene.colours.us : '';
    $('hold').className = want > 0 ? 'hold on' : 'hold';
    if (want !== acked) send(want);
  }
  // The beat: a held grasp is confirmed, a release not yet acknowledged is sent again.
  setInterval(() => { if (live && (want > 0 || acked !== 0)) send(want); }, 50);

  function isSpace(e) { return e.code === 'Space' || e.key === ' '; }
  document.addEventListener('keydown', (e) => {
    if (!isSpace(e) || e.target === $('take')) return;
    e.preventDefault();
    if (seat !== 'yours') { if (!e.repeat) askSeat(false); return; }
    if (!held.key) { held.key = true; grasp(); }
  });
  document.addEventListener('keyup', (e) => {
    if (e.key in arrows) { delete arrows[e.key]; arrowPush(); return; }
    if (!isSpace(e)) return;
    e.preventDefault();
    held.key = false;
    for (const k in arrows) delete arrows[k];
    push = null;
    grasp();
  });
  // Arrows while space is held: up = away from the robot (+x), left = the robot's left (+y), as on the table.
  const ARROWS = { ArrowUp: [1, 0], ArrowDown: [-1, 0], ArrowLeft: [0, 1], ArrowRight: [0, -1] };
  function arrowPush() {
    let x = 0, y = 0;
    for (const k in arrows) { x += ARROWS[k][0]; y += ARROWS[k][1]; }
    push = x || y ? Math.atan2(y, x) * 180 / Math.PI : null;
  }
  document.addEventListener('keydown', (e) => {
    if (!(e.key in ARROWS) || !held.key) return;
    e.preventDefault();
    arrows[e.key] = true;
    arrowPush();
  });
  // A drag on the table while it is held: the push points from the pen to the pointer (beyond 5 mm).
  table.addEventListener('pointermove', (e) => {
    if (!held.pointer || !view || !rows.length) return;
    const r = table.getBoundingClientRect(), k = table.width / r.width;
    const cx = (e.clientX - r.left) * k, cy = (e.clientY - r.top) * k;
    const wx = view.xc - (cy - view.cy) / view.s, wy = view.yc - (cx - view.cx) / view.s;
    const pen = rows[rows.length - 1], dx = wx - pen[X], dy = wy - pen[Y];
    push = Math.hypot(dx, dy) > 0.005 ? Math.atan2(dy, dx) * 180 / Math.PI : null;
    drag = { pen: [pen[X], pen[Y]], at: [wx, wy] };
  });
  table.addEventListener('pointerup', () => { push = null; });
  function holdOn(el, which) {
    el.addEventListener('pointerdown', (e) => {
      if (e.button !== 0) return;
      e.preventDefault();
      if (seat !== 'yours') { askSeat(false); return; }
      el.setPointerCapture(e.pointerId);
      held[which] = true;
      grasp();
    });
    const letGo = () => { if (held[which]) { held[which] = false; grasp(); } };
    el.addEventListener('pointerup', letGo);
    el.addEventListener('pointercancel', letGo);
    el.addEventListener('lostpointercapture', letGo);
  }
  holdOn(table, 'pointer');
  holdOn($('hold'), 'button');
  // The browser says the network is gone: the server will let go within its hold; the page says so at once.
  let offlineK = null;
  window.addEventListener('offline', () => { offlineK = rows.length - 1; status('offline: the robot lets go of any grasp', 'lost'); });
  window.addEventListener('online', () => { if (live) status('connected: you are the teacher', 'on'); });
  window.addEventListener('blur', () => { held.key = held.pointer = held.button = false; grasp(); });
  document.addEventListener('visibilitychange', () => { if (document.hidden) { held.key = held.pointer = held.button = false; grasp(); } });
  slider.addEventListener('input', () => { $('g-val').textContent = Number(slider.value).toFixed(2); grasp(); });
  $('fade').addEventListener('change', () => { fading = $('fade').checked; painted = 0; clearTrail(); });

  // ---- the stream: resumes from the last row this page has ----------------------------------------------
  function connect() {
    if (source) source.close();
    source = new EventSource('/events?tab=' + tab + '&from=' + rows.length);
    source.addEventListener('hello', (e) => {
      const h = JSON.parse(e.data);
      if (h.from < rows.length) { rows.length = h.from; painted = 0; clearTrail(); }
      beatMs = h.beat_ms || beatMs;
      live = true;
      lastRowAt = performance.now();
      acked = 0; // a new stream holds no grasp
      status('connected: you are the teacher', 'on');
      grasp();
    });
    source.onmessage = (e) => {
      lastRowAt = performance.now();
      const batch = JSON.parse(e.data);
      for (const r of batch) rows.push(r);
    };
    source.addEventListener('done', () => {
      done = true;
      live = false;
      source.close();
      status('the run is over: its files are being written to the output folder', 'done');
    });
    source.onerror = () => {
      if (done) return;
      live = false;
      acked = 0;
      if (source.readyState === EventSource.CLOSED) { // refused: ask why, without taking anything
        source = null;
        seat = 'none';
        status('connection refused: checking the seat…', 'lost');
        setTimeout(() => askSeat(true), 500);
      } else {
        status('connection lost: reconnecting…', 'lost');
      }
    };
  }

  // What the robot feels (the latest row's US, from the server) against what the person does.
  // Without a live stream the robot feels no grasp: the server lets go of it within its hold (dead-man).
  function drawGrasp() {
    const r = rows.length ? rows[rows.length - 1] : null;
    const now = performance.now();
    const stale = live && !done && (now - lastRowAt > STALE_MS || navigator.onLine === false);
    if (stale) status('no data from the server: connection stalled…', 'lost');
    else if (live && $('conn').className.indexOf('lost') >= 0) status('connected: you are the teacher', 'on');
    const felt = r && live && !stale ? r[US] : 0;
    const el = $('felt');
    el.textContent = felt > 0 ? 'robot: grasped ' + felt.toFixed(2) : 'robot: no grasp';
    el.className = felt > 0 ? 'grasp on' : 'grasp';
    el.style.background = felt > 0 && scene ? scene.colours.us : '';
    const differs = seat === 'yours' && !done && (want > 0) !== (felt > 0);
    if (!differs) mismatchSince = null;
    else if (mismatchSince === null) mismatchSince = now;
    const w = $('warn');
    if (mismatchSince !== null && now - mismatchSince > WARN_MS) {
      w.textContent = want > 0 ? '⚠ the robot does not feel your grasp' + (live && !stale ? '' : ' (no connection)')
                               : '⚠ the robot still feels a grasp you let go';
      w.hidden = false;
    } else {
      w.hidden = true;
    }
  }

  // ---- drawing ---------------------------------------------------------------------------------------
  // Workspace (m) to canvas pixels as in the paintings: the robot at the bottom, its left (+y) on the left.
  function layout() {
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(table.clientWidth * dpr)), h = Math.max(1, Math.round(table.clientHeight * dpr));
    if (view && view.w === w && view.h === h) return false;
    table.width = trail.width = w;
    table.height = trail.height = h;
    const hx = scene.area_size[0] / 2, hy = scene.area_size[1] / 2, m = 0.02;
    const reach = scene.links[0];
    const x0 = -scene.area_origin[0] - m, x1 = hx + m;
    const y0 = -Math.max(hy, reach) - m, y1 = Math.max(hy, reach) + m;
    const s = Math.min(w / (y1 - y0), h / (x1 - x0));
    view = { w: w, h: h, s: s, cx: w / 2, cy: h / 2, xc: (x0 + x1) / 2, yc: (y0 + y1) / 2 };
    return true;
  }
  const px = (x, y) => [view.cx - (y - view.yc) * view.s, view.cy - (x - view.xc) * view.s];

  function clearTrail() { trail.getContext('2d').clearRect(0, 0, trail.width, trail.height); }

  // Paints the rows not yet on the trail: a segment per row in that row's colour, a ring where a grasp began.
  // With fading on, every FADE_EVERY rows the whole trail loses FADE of its opacity: the last 1000 rows keep
  // two thirds or more of it, rows older than about 6000 the 10 % floor of 8-bit alpha, so the pen stands out.
  function paint() {
    const g = trail.getContext('2d');
    g.lineCap = 'round';
    g.lineJoin = 'round';
    g.lineWidth = Math.max(1, scene.stroke * view.s);
    for (; painted < rows.length; ++painted) {
      const r = rows[painted], p = painted > 0 ? rows[painted - 1] : null;
      if (fading && painted % FADE_EVERY === 0 && painted > 0) {
        g.save();
        g.globalCompositeOperation = 'destination-out';
        g.fillStyle = 'rgba(0, 0, 0, ' + FADE + ')';
        g.fillRect(0, 0, trail.width, trail.height);
        g.restore();
      }
      const a = px(r[X], r[Y]);
      g.strokeStyle = scene.colours[MODES[r[MODE]]];
      g.beginPath();
      if (p && p[SHAPE] === r[SHAPE]) {
        const b = px(p[X], p[Y]);
        g.moveTo(b[0], b[1]);
      } else {
        g.moveTo(a[0], a[1]);
      }
      g.lineTo(a[0], a[1]);
      g.stroke();
      if (r[US] > 0 && (!p || p[US] === 0)) {
        g.save();
        g.strokeStyle = scene.colours.grasp_mark;
        g.lineWidth = Math.max(1, 0.3 * scene.stroke * view.s);
        g.beginPath();
        g.arc(a[0], a[1], 1.2 * scene.stroke * view.s, 0, 2 * Math.PI);
        g.stroke();
        g.restore();
      }
    }
  }

  function drawShape(g, sh) {
    g.beginPath();
    if (sh.type === 'circle') {
      const c = px(sh.c[0], sh.c[1]);
      g.arc(c[0], c[1], sh.r * view.s, 0, 2 * Math.PI);
    } else {
      sh.v.forEach((v, i) => { const p = px(v[0], v[1]); if (i) g.lineTo(p[0], p[1]); else g.moveTo(p[0], p[1]); });
      g.closePath();
    }
    g.stroke();
  }

  // The arm from its joint angles: planar forward kinematics from the shoulder, angles summed from x.
  function drawArm(g, r) {
    let x = -scene.area_origin[0], y = -scene.area_origin[1], a = 0;
    const pts = [px(x, y)];
    for (let i = 0; i < 3; ++i) {
      a += r[Q + i];
      x += scene.links[i] * Math.cos(a);
      y += scene.links[i] * Math.sin(a);
      pts.push(px(x, y));
    }
    g.lineCap = 'round';
    g.lineJoin = 'round';
    g.strokeStyle = 'rgba(60, 60, 60, 0.75)';
    g.lineWidth = Math.max(2, 0.012 * view.s);
    g.beginPath();
    pts.forEach((p, i) => (i ? g.lineTo(p[0], p[1]) : g.moveTo(p[0], p[1])));
    g.stroke();
    g.fillStyle = '#fff';
    for (const p of pts.slice(0, 3)) { g.beginPath(); g.arc(p[0], p[1], 0.004 * view.s, 0, 2 * Math.PI); g.fill(); }
    const tip = pts[3];
    if (r[US] > 0) {
      g.fillStyle = 'rgba(178, 24, 43, 0.25)';
      g.beginPath();
      g.arc(tip[0], tip[1], 0.012 * view.s, 0, 2 * Math.PI);
      g.fill();
    }
    g.fillStyle = '#000';
    g.beginPath();
    g.arc(tip[0], tip[1], 0.0035 * view.s, 0, 2 * Math.PI);
    g.fill();
  }

  function drawTable() {
    if (layout()) { painted = 0; clearTrail(); }
    paint();
    const g = table.getContext('2d');
    g.setTransform(1, 0, 0, 1, 0, 0);
    g.clearRect(0, 0, view.w, view.h);
    const c0 = px(scene.area_size[0] / 2, scene.area_size[1] / 2);
    g.fillStyle = scene.colours.area;
    g.fillRect(c0[0], c0[1], scene.area_size[1] * view.s, scene.area_size[0] * view.s);
    const last = rows.length ? rows[rows.length - 1] : null;
    const si = last ? last[SHAPE] : 0;
    g.strokeStyle = scene.colours.shape;
    g.lineWidth = Math.max(1.5, 0.0015 * view.s);
    drawShape(g, scene.shapes[Math.min(si, scene.shapes.length - 1)]);
    const home = px(scene.home[si][0], scene.home[si][1]), hs = 0.006 * view.s;
    g.strokeStyle = '#777';
    g.lineWidth = Math.max(1, 0.0015 * view.s);
    g.beginPath();
    g.moveTo(home[0] - hs, home[1]); g.lineTo(home[0] + hs, home[1]);
    g.moveTo(home[0], home[1] - hs); g.lineTo(home[0], home[1] + hs);
    g.stroke();
    g.drawImage(trail, 0, 0);
    if (last) drawArm(g, last);
    if (last && last.length > DIR) { // the direction the robot decoded (or learned): an arrow from the pen, 2 cm
      const a = px(last[X], last[Y]), b = px(last[X] + 0.02 * Math.cos(last[DIR]), last[Y] + 0.02 * Math.sin(last[DIR]));
      g.save();
      g.strokeStyle = scene.colours.us;
      g.lineWidth = Math.max(2, 0.002 * view.s);
      g.beginPath();
      g.moveTo(a[0], a[1]);
      g.lineTo(b[0], b[1]);
      g.stroke();
      g.restore();
    }
  }

  function drawStrip() {
    const dpr = window.devicePixelRatio || 1;
    const w = Math.round(strip.clientWidth * dpr), h = Math.round(strip.clientHeight * dpr);
    if (strip.width !== w || strip.height !== h) { strip.width = w; strip.height = h; }
    const g = strip.getContext('2d');
    g.clearRect(0, 0, w, h);
    const n = Math.round(STRIP_S / scene.period), from = Math.max(0, rows.length - n);
    const xAt = (i) => ((i - (rows.length - n)) / n) * w, yAt = (v) => h - 2 - v * (h - 4);
    g.fillStyle = scene.colours.us;
    for (let i = from; i < rows.length; ++i)
      if (rows[i][US] > 0) g.fillRect(xAt(i), yAt(rows[i][US]), Math.max(1, w / n), h - 2 - yAt(rows[i][US]));
    g.strokeStyle = scene.colours.cr;
    g.lineWidth = 1.5 * dpr;
    g.beginPath();
    for (let i = from; i < rows.length; ++i) (i === from ? g.moveTo : g.lineTo).call(g, xAt(i), yAt(rows[i][CR]));
    g.stroke();
  }

  function drawSignals() {
    const r = rows.length ? rows[rows.length - 1] : null;
    $('k').textContent = r ? r[K] + 1 : 0;
    const t = r ? (r[K] + 1) * scene.period : 0;
    $('clock').textContent = t.toFixed(1) + ' s of ' + (scene.iterations * scene.period).toFixed(0) + ' s (' +
      scene.condition + ', ' + scene.speed + '× real time)';
    const lamps = $('cs').children;
    for (let i = 0; i < lamps.length; ++i) {
      const on = r && (r[CS] >> i) & 1;
      lamps[i].style.background = on ? scene.colours.cs : '';
    }
    const us = r ? r[US] : 0, cr = r ? r[CR] : 0;
    $('us-bar').style.width = (100 * us).toFixed(1) + '%';
    $('cr-bar').style.width = (100 * cr).toFixed(1) + '%';
    $('us-val').textContent = us.toFixed(2);
    $('cr-val').textContent = cr.toFixed(2);
  }

  function frame() {
    drawTable();
    drawStrip();
    drawSignals();
    drawGrasp();
    window.requestAnimationFrame(frame);
  }

  // ---- for automation and tests ----------------------------------------------------------------------
  window.dacpaint = {
    // The latest iteration; k = -1 before the first row has arrived.
    state: function () {
      const r = rows.length ? rows[rows.length - 1] : null;
      const n = scene ? scene.iterations : null;
      const common = { iterations: n, done: done, live: live, seat: seat, want: want, rows: rows.length, offline_k: offlineK,
                       warning: $('warn').hidden ? '' : $('warn').textContent };
      if (!r) return Object.assign({ k: -1, inside: false, x: null, y: null, us: 0, cr: 0, h: 0, mode: 'explore' }, common);
      return Object.assign({ k: r[K], inside: r[INSIDE] === 1, x: r[X], y: r[Y], us: r[US], cr: r[CR], h: r[H],
                             mode: MODES[r[MODE]], dir: r.length > DIR ? r[DIR] : null, push: push, drag: drag },
                           common);
    },
    // The grasp changes the run applied from this page's posts, with the iteration each applies from.
    log: function () { return log.slice(); },
    // Where a pointer must be (client pixels) to point at the table's (x, y), metres; null before the scene.
    clientAt: function (x, y) {
      if (!view) return null;
      const r = table.getBoundingClientRect(), k = table.width / r.width, p = px(x, y);
      return [r.left + p[0] / k, r.top + p[1] / k];
    },
    // Whether the rows received are exactly 0..n-1, each once (a resumed stream sends only what is missing).
    rowsContiguous: function () { return rows.every((r, i) => r[K] === i); },
    // The run's US (the grasp the robot felt) from row `from` on, as the server sent it.
    us: function (from) { return rows.slice(from).map((r) => r[US]); },
    // From row `from` on: the US and the direction the robot decoded (radians from +x; null: none).
    rows: function (from) { return rows.slice(from).map((r) => ({ us: r[US], dir: r.length > DIR ? r[DIR] : null })); },
    // Forgets the row the last 'offline' event saw (a test goes offline more than once).
    clearOffline: function () { offlineK = null; },
  };

  fetch('/scene.json')
    .then((r) => r.json())
    .then((s) => {
      scene = s;
      $('iterations').textContent = s.iterations;
      $('us-bar').style.background = s.colours.us;
      $('cr-bar').style.background = s.colours.cr;
      for (const m of MODES) document.querySelector('.sw.' + m).style.background = s.colours[m];
      document.querySelector('.sw.ring').style.borderColor = s.colours.grasp_mark;
      status('waiting for a teacher');
      showSeat('This run is waiting for its teacher.', true);
      askSeat(true); // a reload of the teacher's own tab goes on; a free seat waits for the person's act
      window.requestAnimationFrame(frame);
    })
    .catch((e) => status('cannot load the scene: ' + e, 'lost'));
  table.focus();
})();
