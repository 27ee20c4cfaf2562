// Sweep sections: the reference equilibria top-down with a clicked run, the (η0, ε) scatter,
// the histograms of q, and the Monte Carlo solve-time histograms.
var sweepStates = [];

// A histogram bin's bar: b.ok successes solid, b.bad failures stacked on top, faint.
function stackedBar(bars, x0, w, Y, b, color, tip) {
  if (b.ok) {
    tooltip(el(bars, 'rect', {'class': 'bar', x: x0, y: Y(b.ok), width: w,
                              height: Y(0) - Y(b.ok), fill: color}), tip);
  }
  if (b.bad) {
    tooltip(el(bars, 'rect', {'class': 'bar', x: x0, y: Y(b.ok + b.bad), width: w,
                              height: Y(b.ok) - Y(b.ok + b.bad), fill: color,
                              'fill-opacity': 0.3, stroke: color, 'stroke-width': 1}), tip);
  }
}

// A histogram's title, run count and success/failure legend; returns where the legend ends.
function histogramHeader(svg, box, solver, color, failure) {
  el(svg, 'text', {'class': 'title', x: box.l, y: 18, fill: color}, solverLabel(solver.name));
  el(svg, 'text', {x: box.r, y: 18, 'text-anchor': 'end'}, solver.runs.length + ' runs');
  var lx = box.l, ly = 40;
  el(svg, 'rect', {x: lx, y: ly - 10, width: 12, height: 12, fill: color});
  el(svg, 'text', {x: lx + 17, y: ly}, 'success');
  lx += 80;
  el(svg, 'rect', {x: lx, y: ly - 10, width: 12, height: 12, fill: color, 'fill-opacity': 0.3,
                   stroke: color});
  el(svg, 'text', {x: lx + 17, y: ly}, failure);
  return lx + 250;
}

// Tick marks and labels at `values` under a histogram's logarithmic x axis; returns their group.
function logTicks(svg, box, X, values) {
  var tl = el(svg, 'g', {'class': 'ticks'});
  values.forEach(function (v) {
    var px = X(v);
    el(tl, 'line', {x1: px, x2: px, y1: box.b, y2: box.b + 4, stroke: '#495057'});
    el(tl, 'text', {x: px, y: box.b + 17, 'text-anchor': 'middle'}, fmt(v));
  });
  return tl;
}

function hexToRgb(h) {
  return [parseInt(h.substr(1, 2), 16), parseInt(h.substr(3, 2), 16),
          parseInt(h.substr(5, 2), 16)];
}
var PLASMA_RGB = PLASMA.map(hexToRgb);
function plasma(t) {
  t = Math.max(0, Math.min(1, t)) * (PLASMA_RGB.length - 1);
  var i = Math.min(Math.floor(t), PLASMA_RGB.length - 2), f = t - i;
  var a = PLASMA_RGB[i], b = PLASMA_RGB[i + 1];
  return 'rgb(' + [0, 1, 2].map(function (c) {
    return Math.round(a[c] + f * (b[c] - a[c]));
  }).join(',') + ')';
}

// for its count label.
function countAxis(ymax, box) {
  var yt = ticks(0, ymax, 5);
  if (yt.step < 1) yt = {values: [0, 1], step: 1};
  while (yt.values.length > 1 && yt.values[yt.values.length - 1] < ymax) {
    yt.values.push(yt.values[yt.values.length - 1] + yt.step);
  }
  var ytop = Math.max(ymax * 1.15, yt.values[yt.values.length - 1]);
  return {ticks: yt, y: function (v) { return box.b - v / ytop * (box.b - box.t); }};
}
// The selected run is stored every `stride` steps: interpolate between stored steps.
function runPositionAt(run, stride, p, k) {
  var s = k / stride, i = Math.floor(s), f = s - i, n = run.positions.length;
  if (!n) return null;
  if (i >= n - 1) return run.positions[n - 1][p];
  var a = run.positions[i][p], b = run.positions[i + 1][p];
  if (!a || !b) return f < 0.5 ? a : b;
  return [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])];
}

// The run overlaid on the references, at step k.
function placeRun(st, k) {
  if (!st.run) return;
  st.run.squares.forEach(function (sq, p) {
    place(sq, runPositionAt(st.run.data, st.run.stride, p, k), st.road.X, st.road.Y, -5, -5);
  });
}

function selectRun(si, solverName, index) {
  var st = sweepStates[si];
  if (!st) return;
  var game = st.game;
  while (st.road.overlay.firstChild) st.road.overlay.removeChild(st.road.overlay.firstChild);
  st.run = null;
  st.rings.forEach(function (r) { r.node.setAttribute('visibility', 'hidden'); });
  var solver = null;
  game.solvers.forEach(function (s) { if (s.name === solverName) solver = s; });
  if (!solver) return;
  var row = null;
  solver.runs.forEach(function (r) { if (r.index === index) row = r; });
  if (!row) return;
  st.rings.forEach(function (r) {
    if (r.solver === solverName && r.index === index) {
      r.node.setAttribute('cx', r.cx);
      r.node.setAttribute('cy', r.cy);
      r.node.setAttribute('visibility', 'visible');
    }
  });
  var text = solverName + ' run ' + index + ': η0 = ' + fmt(row.eta0) + ', ε = ' +
      fmt(row.epsilon) + ' m, q = ' + (row.q === null ? 'n/a' : fmt(row.q) + ' m') + ', ' +
      row.status + ' after ' + row.iterations + ' iterations, ' + fmt(row.time) + ' s — ' +
      (row.success ? 'success' : 'failure') + '.';
  var traj = null;
  if (solver.trajectories) {
    solver.trajectories.runs.forEach(function (r) { if (r.index === index) traj = r; });
  }
  if (!traj) {
    st.info.textContent = text + ' No trajectory is stored for this run' +
        (solver.trajectories ? '.' : ' (no trajectories_' + solverName + '.json).');
    st.clear.hidden = false;
    return;
  }
  st.info.textContent = text + ' Shown dotted, positions as squares' +
      (traj.log ? '; its convergence is drawn with the references\' below.' :
                  '; the sweep stored no log of it, so its convergence is not shown.');
  st.showConvergence(traj.log ? {label: solverName + ' run ' + index, dash: '1.5 4',
                                 color: solverColor(solverName), log: traj.log} : null);
  st.clear.hidden = false;
  var squares = [];
  game.players.forEach(function (player, p) {
    var pts = traj.positions.map(function (step) { return step[p]; });
    el(st.road.overlay, 'path', {d: pathData(pts, st.road.X, st.road.Y), stroke: playerColor(p),
                             'stroke-dasharray': '1.5 4', 'stroke-linecap': 'round'});
    squares.push(el(st.road.overlay, 'rect', {'class': 'run-marker', width: 10, height: 10,
                                          fill: playerColor(p), stroke: '#212529',
                                          'stroke-width': 1}));
  });
  st.run = {data: traj, stride: solver.trajectories.stride, squares: squares};
  placeRun(st, st.step);
}

function clearRun(si) {
  var st = sweepStates[si];
  while (st.road.overlay.firstChild) st.road.overlay.removeChild(st.road.overlay.firstChild);
  st.run = null;
  st.showConvergence(null);
  st.rings.forEach(function (r) { r.node.setAttribute('visibility', 'hidden'); });
  st.info.textContent = 'Click a point in a scatter plot below to overlay that run\'s ' +
      'trajectory (dotted) and its positions (squares).';
  st.clear.hidden = true;
}

// ----- (η0, ε) scatter ---------------------------------------------------------------------
function range(values, given) {
  var lo = given ? given[0] : Math.min.apply(null, values);
  var hi = given ? given[1] : Math.max.apply(null, values);
  if (!isFinite(lo) || !isFinite(hi)) { lo = 0; hi = 1; }
  if (hi - lo < 1e-9) { lo -= 0.5; hi += 0.5; }
  var pad = 0.04 * (hi - lo);
  return [lo - pad, hi + pad];
}

function drawScatter(st, solver, svg) {
  var game = st.game, W = 570, H = 420;
  var box = {l: 62, t: 58, r: W - 100, b: H - 50};
  sized(svg, W, H);
  var runs = solver.runs;
  var qmax = 4 * game.q_star;
  var xr = range(runs.map(function (r) { return r.eta0; }), game.eta0_range);
  var yr = range(runs.map(function (r) { return r.epsilon; }), game.epsilon_range);
  var X = function (v) { return box.l + (v - xr[0]) / (xr[1] - xr[0]) * (box.r - box.l); };
  var Y = function (v) { return box.b - (v - yr[0]) / (yr[1] - yr[0]) * (box.b - box.t); };
  drawAxes(svg, box, X, Y, ticks(xr[0], xr[1], 6), ticks(yr[0], yr[1], 6),
           'initial step size η0', 'trust region ε (m)');
  var successes = runs.filter(function (r) { return r.success; }).length;
  el(svg, 'text', {'class': 'title', x: box.l, y: 18, fill: solverColor(solver.name)},
     solverLabel(solver.name));
  el(svg, 'text', {x: box.r, y: 18, 'text-anchor': 'end'},
     successes + ' of ' + runs.length + ' runs succeed');
  // Legend.
  var ly = 42, lx = box.l + 6;
  el(svg, 'circle', {cx: lx, cy: ly - 4, r: 5, fill: plasma(0.1), stroke: '#212529',
                     'stroke-width': 0.6});
  el(svg, 'text', {x: lx + 10, y: ly}, 'success (converged, q ≤ q*)');
  lx += 200;
  crossPath(svg, lx, ly - 4, 5, plasma(0.85));
  el(svg, 'text', {x: lx + 10, y: ly}, 'failure');
  lx += 70;
  crossPath(svg, lx, ly - 4, 5, NA_COLOR);
  el(svg, 'text', {x: lx + 10, y: ly}, 'failure, no finite q');

  var layer = el(svg, 'g', {'class': 'points'});
  // Failures first, so that successes stay visible where they overlap.
  var ordered = runs.slice().sort(function (a, b) {
    return (a.success ? 1 : 0) - (b.success ? 1 : 0);
  });
  ordered.forEach(function (r) {
    var x = X(r.eta0), y = Y(r.epsilon), node;
    var color = r.q === null ? NA_COLOR : plasma(r.q / qmax);
    if (r.success) {
      node = el(layer, 'circle', {'class': 'point success', cx: x.toFixed(1), cy: y.toFixed(1),
                                  r: 5, fill: color, stroke: '#212529', 'stroke-width': 0.6});
    } else {
      node = crossPath(layer, x, y, 5, color);
      node.setAttribute('class', 'point failure');
    }
    tooltip(node, 'run ' + r.index + ': η0 = ' + fmt(r.eta0) + ', ε = ' + fmt(r.epsilon) +
            ' m, q = ' + (r.q === null ? 'n/a' : fmt(r.q) + ' m') + ', ' + r.status + ', ' +
            r.iterations + ' iterations, ' + fmt(r.time) + ' s (click to show)');
    node.addEventListener('click', function () { selectRun(st.index, solver.name, r.index); });
  });
  if (!runs.length) {
    el(svg, 'text', {x: (box.l + box.r) / 2, y: (box.t + box.b) / 2, 'text-anchor': 'middle'},
       'no completed runs');
  }
  var ring = el(svg, 'circle', {'class': 'selection', r: 10, fill: 'none', stroke: '#212529',
                                'stroke-width': 2, visibility: 'hidden'});
  runs.forEach(function (r) {
    st.rings.push({node: ring, solver: solver.name, index: r.index,
                   cx: X(r.eta0).toFixed(1), cy: Y(r.epsilon).toFixed(1)});
  });

  // Colour bar: q from 0 to 4 q*, clipped above.
  var bx = box.r + 24, bw = 14, n = 64, bh = box.b - box.t;
  var bar = el(svg, 'g', {'class': 'colorbar'});
  for (var i = 0; i < n; ++i) {
    el(bar, 'rect', {x: bx, y: (box.b - (i + 1) * bh / n).toFixed(2), width: bw,
                     height: (bh / n + 0.6).toFixed(2), fill: plasma((i + 0.5) / n)});
  }
  el(bar, 'rect', {x: bx, y: box.t, width: bw, height: bh, fill: 'none', stroke: '#868e96'});
  for (var j = 0; j <= 4; ++j) {
    var ty = box.b - j / 4 * bh;
    el(bar, 'line', {x1: bx + bw, x2: bx + bw + 4, y1: ty, y2: ty, stroke: '#495057'});
    el(bar, 'text', {x: bx + bw + 7, y: ty + 4},
       (j === 4 ? '≥ ' : '') + fmt(j * game.q_star) + (j === 1 ? ' (q*)' : ''));
  }
  el(bar, 'text', {'class': 'axis-label', x: bx + bw / 2, y: box.t - 12,
                   'text-anchor': 'middle'}, 'q (m)');
}

function crossPath(parent, x, y, r, color) {
  var d = 'M' + (x - r) + ' ' + (y - r) + 'L' + (x + r) + ' ' + (y + r) +
          'M' + (x - r) + ' ' + (y + r) + 'L' + (x + r) + ' ' + (y - r);
  return el(parent, 'path', {d: d, stroke: color, 'stroke-width': 2.2, fill: 'none',
                             'stroke-linecap': 'round'});
}

// ----- histograms of q ---------------------------------------------------------------------
var BINS_PER_DECADE = 4;

// Shared bins of every solver's q: log-spaced with an edge at q*.
function histogramBins(game) {
  var qs = [];
  game.solvers.forEach(function (s) {
    s.runs.forEach(function (r) { if (r.q !== null && r.q > 0) qs.push(r.q); });
  });
  var B = BINS_PER_DECADE, jlo = -B, jhi = B;
  if (qs.length) {
    jlo = Math.min(jlo, Math.floor(B * Math.log10(Math.min.apply(null, qs) / game.q_star)));
    jhi = Math.max(jhi, Math.ceil(B * Math.log10(Math.max.apply(null, qs) / game.q_star)));
  }
  jlo = Math.max(jlo, -5 * B);
  jhi = Math.min(jhi, 5 * B);
  var counts = game.solvers.map(function (s) {
    var bins = [];
    for (var j = jlo; j < jhi; ++j) bins.push({ok: 0, bad: 0});
    var na = 0;
    s.runs.forEach(function (r) {
      if (r.q === null) { ++na; return; }
      var j = r.q > 0 ? Math.floor(B * Math.log10(r.q / game.q_star) + 1e-9) : jlo;
      j = Math.max(jlo, Math.min(jhi - 1, j)) - jlo;
      if (r.success) ++bins[j].ok; else ++bins[j].bad;
    });
    return {bins: bins, na: na};
  });
  var ymax = 1;
  counts.forEach(function (c) {
    c.bins.forEach(function (b) { ymax = Math.max(ymax, b.ok + b.bad); });
    ymax = Math.max(ymax, c.na);
  });
  return {jlo: jlo, jhi: jhi, counts: counts, ymax: ymax};
}

function drawHistogram(st, solverIndex, bins, svg) {
  var game = st.game, solver = game.solvers[solverIndex], W = 570, H = 340;
  var box = {l: 58, t: 66, r: W - 14, b: H - 52};
  sized(svg, W, H);
  var counts = bins.counts[solverIndex];
  var qs = game.q_star, B = BINS_PER_DECADE;
  var lo = Math.log10(qs) + bins.jlo / B, hi = Math.log10(qs) + bins.jhi / B;
  var naWidth = 46, gap = 18;
  var logRight = box.r - naWidth - gap;
  var X = function (q) { return box.l + (Math.log10(q) - lo) / (hi - lo) * (logRight - box.l); };
  var countsAxis = countAxis(bins.ymax, box), yt = countsAxis.ticks, Y = countsAxis.y;
  var decades = [];
  for (var d = Math.ceil(lo - 1e-9); d <= hi + 1e-9; ++d) decades.push(Math.pow(10, d));
  drawAxes(svg, box, X, Y, null, yt, 'q (m), logarithmic', 'runs', {yfmt: String});
  var tl = logTicks(svg, box, X, decades);
  // An axis break between the log axis and the n/a bar.
  el(svg, 'rect', {x: logRight + 4, y: box.b - 2, width: gap - 8, height: 4, fill: '#fff'});
  [logRight + 4, logRight + gap - 4].forEach(function (bx) {
    el(svg, 'line', {x1: bx - 3, x2: bx + 3, y1: box.b + 5, y2: box.b - 5, stroke: '#868e96',
                     'stroke-width': 1.2});
  });
  var color = solverColor(solver.name);
  var bars = el(svg, 'g', {'class': 'bars'});
  counts.bins.forEach(function (b, j) {
    var q0 = qs * Math.pow(10, (bins.jlo + j) / B);
    var q1 = qs * Math.pow(10, (bins.jlo + j + 1) / B);
    var x0 = X(q0) + 0.75, w = Math.max(1, X(q1) - X(q0) - 1.5);
    var tip = fmt(q0) + '–' + fmt(q1) + ' m: ' + b.ok + ' successes, ' + b.bad + ' failures';
    stackedBar(bars, x0, w, Y, b, color, tip);
  });
  var nx = logRight + gap + 6, nw = naWidth - 12;
  if (counts.na) {
    tooltip(el(bars, 'rect', {'class': 'bar na', x: nx, y: Y(counts.na), width: nw,
                              height: Y(0) - Y(counts.na), fill: NA_COLOR}),
            counts.na + ' runs without a finite trajectory');
    el(svg, 'text', {x: nx + nw / 2, y: Y(counts.na) - 4, 'text-anchor': 'middle'},
       String(counts.na));
  }
  el(tl, 'text', {x: nx + nw / 2, y: box.b + 17, 'text-anchor': 'middle'}, 'n/a');
  // Threshold.
  var qx = X(qs);
  el(svg, 'line', {'class': 'qstar', x1: qx, x2: qx, y1: box.t - 5, y2: box.b, stroke: '#212529',
                   'stroke-width': 1.5, 'stroke-dasharray': '6 4'});
  el(svg, 'text', {'class': 'qstar-label', x: qx, y: box.t - 9, 'text-anchor': 'middle'},
     'q* = ' + (Number.isInteger(qs) ? qs.toFixed(1) : fmt(qs)) + ' m');
  var lx = histogramHeader(svg, box, solver, color, 'failure (not converged or q > q*)'), ly = 40;
  el(svg, 'rect', {x: lx, y: ly - 10, width: 12, height: 12, fill: NA_COLOR});
  el(svg, 'text', {x: lx + 17, y: ly}, 'no finite q');
}

// ----- histograms of Monte Carlo solve times -----------------------------------------------
var TIME_BINS_PER_DECADE = 8;

// Shared log-spaced bins over every solver's solve times, edges at 10^(j/B).
function timeBins(mc) {
  var ts = [], B = TIME_BINS_PER_DECADE;
  mc.solvers.forEach(function (s) {
    s.runs.forEach(function (r) { if (r.time > 0) ts.push(r.time); });
  });
  var jlo = -B, jhi = 0;
  if (ts.length) {
    jlo = Math.floor(B * Math.log10(Math.min.apply(null, ts)) + 1e-9);
    jhi = Math.max(jlo + 1, Math.floor(B * Math.log10(Math.max.apply(null, ts)) + 1e-9) + 1);
  }
  var counts = mc.solvers.map(function (s) {
    var bins = [];
    for (var j = jlo; j < jhi; ++j) bins.push({ok: 0, bad: 0});
    s.runs.forEach(function (r) {
      var j = r.time > 0 ? Math.floor(B * Math.log10(r.time) + 1e-9) : jlo;
      j = Math.max(jlo, Math.min(jhi - 1, j)) - jlo;
      if (r.success) ++bins[j].ok; else ++bins[j].bad;
    });
    return bins;
  });
  var ymax = 1;
  counts.forEach(function (c) { c.forEach(function (b) { ymax = Math.max(ymax, b.ok + b.bad); }); });
  return {jlo: jlo, jhi: jhi, counts: counts, ymax: ymax};
}

function drawTimeHistogram(mc, solverIndex, bins, svg) {
  var solver = mc.solvers[solverIndex], W = 570, H = 340, B = TIME_BINS_PER_DECADE;
  var box = {l: 58, t: 66, r: W - 14, b: H - 52};
  sized(svg, W, H);
  var lo = bins.jlo / B, hi = bins.jhi / B;
  var X = function (t) { return box.l + (Math.log10(t) - lo) / (hi - lo) * (box.r - box.l); };
  var countsAxis = countAxis(bins.ymax, box), yt = countsAxis.ticks, Y = countsAxis.y;
  // Ticks at 1, 2 and 5 times each power of ten inside the axis.
  var xt = [];
  for (var d = Math.floor(lo) - 1; d <= Math.ceil(hi); ++d) {
    [1, 2, 5].forEach(function (m) {
      var t = m * Math.pow(10, d), v = Math.log10(t);
      if (v >= lo - 1e-9 && v <= hi + 1e-9) xt.push(t);
    });
  }
  drawAxes(svg, box, X, Y, null, yt, 'solve time (s), logarithmic', 'runs', {yfmt: String});
  logTicks(svg, box, X, xt);
  var color = solverColor(solver.name);
  var bars = el(svg, 'g', {'class': 'bars'});
  bins.counts[solverIndex].forEach(function (b, j) {
    var t0 = Math.pow(10, (bins.jlo + j) / B), t1 = Math.pow(10, (bins.jlo + j + 1) / B);
    var x0 = X(t0) + 0.75, w = Math.max(1, X(t1) - X(t0) - 1.5);
    var tip = fmt(t0) + '–' + fmt(t1) + ' s: ' + b.ok + ' successes, ' + b.bad + ' failures';
    stackedBar(bars, x0, w, Y, b, color, tip);
  });
  // Percentile markers, labels staggered so that close ones stay readable.
  [['p50', solver.p50], ['p90', solver.p90], ['p99', solver.p99]].forEach(function (p, i) {
    if (p[1] === null || !(p[1] > 0)) return;
    var px = X(p[1]);
    el(svg, 'line', {'class': 'percentile', x1: px, x2: px, y1: box.t, y2: box.b,
                     stroke: '#212529', 'stroke-width': 1.2, 'stroke-dasharray': '5 3'});
    el(svg, 'text', {'class': 'halo', x: px + 3, y: box.t + 12 + 12 * i},
       p[0] + ' ' + fmt(p[1]) + ' s');
  });
  histogramHeader(svg, box, solver, color, 'failure (not converged, or not finite)');
}

function setupMonteCarlo(mc, section) {
  var bins = timeBins(mc);
  var hists = section.querySelectorAll('svg.time-histogram');
  mc.solvers.forEach(function (s, i) { if (hists[i]) drawTimeHistogram(mc, i, bins, hists[i]); });
}

// ----- wiring ------------------------------------------------------------------------------
function setupSweep(si, game, section) {
  if (game.monte_carlo) setupMonteCarlo(game.monte_carlo, section);
  if (!game.solvers) return;  // Monte Carlo runs only: no (η0, ε) sweep to draw
  var styles = trackStyles(game.solvers.map(function (s) { return s.name; }));
  var tracks = game.solvers.map(function (s, n) {
    return {label: s.name + ' reference', paths: s.reference.paths, dash: styles[n].dash,
            filled: styles[n].filled, status: s.reference.status};
  });
  var road = drawRoad(section.querySelector('svg.topdown'), 'flinq-clip-' + si,
                      {players: game.players, polylines: game.polylines, tracks: tracks,
                       extraStyles: [{label: 'selected run', dash: '1.5 4'}]});
  var st = {index: si, game: game, road: road, run: null, rings: [], horizon: game.horizon,
            dt: game.dt, info: section.querySelector('.run-info'),
            clear: section.querySelector('.clear-run')};
  st.onStep = function (k) { placeRoad(road, k); placeRun(st, k); };
  sweepStates[si] = st;
  var scatters = section.querySelectorAll('svg.scatter');
  game.solvers.forEach(function (s, i) { if (scatters[i]) drawScatter(st, s, scatters[i]); });
  var bins = histogramBins(game);
  var hists = section.querySelectorAll('svg.histogram');
  game.solvers.forEach(function (s, i) { if (hists[i]) drawHistogram(st, i, bins, hists[i]); });
  st.clear.addEventListener('click', function () { clearRun(si); });
  // The references' convergence, and a clicked run's when the sweep stored its log.
  var references = game.solvers.map(function (s, n) {
    return {label: s.name + ' reference', dash: styles[n].dash, color: solverColor(s.name),
            log: s.reference.log};
  });
  var convergence = section.querySelector('.convergence');
  st.showConvergence = function (run) {
    while (convergence.firstChild) convergence.removeChild(convergence.firstChild);
    drawConvergence(convergence, game.players, run ? references.concat([run]) : references);
  };
  st.showConvergence(null);
  wirePlayback(st, section);
}
