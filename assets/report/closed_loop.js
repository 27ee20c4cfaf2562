// Closed-loop sections (flinq mpc -o): the executed path so far and the horizon planned at the
// latest replan on the road, a latency histogram against the budget, and per-replan timelines
// of latency and iterations coloured by status.
var loopStates = [];
var STATUS_COLORS = {converged: '#2b8a3e', best_iterate: '#1971c2', not_converged: '#e67700',
                     fallback: '#c92a2a', failed: '#212529'};
var PLAN_DASH = '6 4';

function statusColor(status) { return STATUS_COLORS[status] || NA_COLOR; }

// The last replan at or before step k (replans are in step order).
function replanAt(replans, k) {
  var found = -1;
  for (var r = 0; r < replans.length && replans[r].step <= k; ++r) found = r;
  return found;
}

// Histogram of the latencies (ms) with the budget as a vertical line; bars past it are red.
function latencyHistogram(svg, latencies, budget) {
  var W = 520, H = 230, box = {l: 58, t: 30, r: W - 14, b: H - 46};
  sized(svg, W, H);
  el(svg, 'text', {'class': 'title', x: box.l, y: 16},
     'Replan latency (' + latencies.length + ' replans after the first)');
  var values = latencies.filter(function (v) { return v !== null && isFinite(v); });
  if (!values.length) {
    el(svg, 'text', {'class': 'no-data', x: (box.l + box.r) / 2, y: (box.t + box.b) / 2,
                     'text-anchor': 'middle'}, 'no replans after the first');
    return;
  }
  var hi = Math.max.apply(null, values.concat(budget !== null ? [budget * 1.1] : []));
  var bins = 24, width = hi / bins, counts = [];
  for (var b = 0; b < bins; ++b) counts.push(0);
  values.forEach(function (v) { counts[Math.min(bins - 1, Math.floor(v / width))] += 1; });
  var ymax = Math.max.apply(null, counts) * 1.15;
  var X = function (v) { return box.l + v / hi * (box.r - box.l); };
  var Y = function (c) { return box.b - c / ymax * (box.b - box.t); };
  var yt = ticks(0, ymax, 5);
  yt.values = yt.values.filter(function (v) { return Math.round(v) === v; });
  drawAxes(svg, box, X, Y, ticks(0, hi, 6), yt, 'latency (ms)', 'replans');
  var bars = el(svg, 'g', {'class': 'bars'});
  counts.forEach(function (c, b) {
    if (!c) return;
    var over = budget !== null && (b + 1) * width > budget;
    tooltip(el(bars, 'rect', {'class': over ? 'bar over' : 'bar', x: X(b * width) + 0.5,
                              y: Y(c), width: Math.max(1, X(width) - X(0) - 1),
                              height: box.b - Y(c), fill: over ? '#e03131' : '#4c6ef5',
                              'data-count': c}),
            c + ' replans of ' + fmt(b * width) + '–' + fmt((b + 1) * width) + ' ms');
  });
  if (budget !== null) {
    el(svg, 'line', {'class': 'budget', x1: X(budget), x2: X(budget), y1: box.t, y2: box.b,
                     stroke: '#c92a2a', 'stroke-width': 2, 'stroke-dasharray': '5 3'});
    el(svg, 'text', {'class': 'halo', x: X(budget) - 4, y: box.t + 14, 'text-anchor': 'end',
                     fill: '#c92a2a'}, 'budget ' + fmt(budget) + ' ms');
  }
}

// Per replan of a run: `key` at its time, a point coloured by status; a cursor at time t.
function replanTimeline(svg, replans, key, opts) {
  var W = 520, H = 220, box = {l: 58, t: 46, r: W - 14, b: H - 46};
  sized(svg, W, H);
  el(svg, 'text', {'class': 'title', x: box.l, y: 16}, opts.title);
  var used = [];
  replans.forEach(function (r) { if (used.indexOf(r.status) < 0) used.push(r.status); });
  var lx = box.l;
  used.forEach(function (status) {
    el(svg, 'circle', {cx: lx + 5, cy: 30, r: 4.5, fill: statusColor(status)});
    el(svg, 'text', {x: lx + 14, y: 34}, status);
    lx += 30 + 7 * status.length;
  });
  if (replans.some(function (r) { return !r.deadline_met; })) {
    el(svg, 'circle', {cx: lx + 5, cy: 30, r: 5, fill: 'none', stroke: '#e03131',
                       'stroke-width': 1.5});
    el(svg, 'text', {x: lx + 14, y: 34}, 'deadline missed');
  }
  var values = replans.map(function (r) { return r[key]; });
  var finite = values.filter(function (v) { return v !== null && isFinite(v); });
  var ymax = Math.max.apply(null, finite.concat(opts.line !== null ? [opts.line] : [], [1]));
  ymax *= 1.1;
  var X = function (t) { return box.l + (t - opts.t0) / (opts.t1 - opts.t0) * (box.r - box.l); };
  var Y = function (v) { return box.b - v / ymax * (box.b - box.t); };
  drawAxes(svg, box, X, Y, ticks(opts.t0, opts.t1, 6), ticks(0, ymax, 5), 't (s)', opts.ylabel);
  if (opts.line !== null) {
    el(svg, 'line', {'class': 'budget', x1: box.l, x2: box.r, y1: Y(opts.line), y2: Y(opts.line),
                     stroke: '#c92a2a', 'stroke-width': 1.5, 'stroke-dasharray': '5 3'});
  }
  var points = el(svg, 'g', {'class': 'replans'});
  replans.forEach(function (r, n) {
    var v = values[n];
    if (v === null || !isFinite(v)) return;
    // A missed deadline is ringed in red.
    tooltip(el(points, 'circle', {'class': 'replan', cx: X(r.t).toFixed(2), cy: Y(v).toFixed(2),
                                  r: r.deadline_met ? 3.5 : 5, fill: statusColor(r.status),
                                  'data-status': r.status, 'data-replan': n,
                                  stroke: r.deadline_met ? 'none' : '#e03131',
                                  'stroke-width': 1.5}),
            't = ' + r.t.toFixed(2) + ' s: ' + r.status + ', ' + fmt(r.latency_ms) + ' ms, ' +
                r.iterations + ' iterations' + (r.deadline_met ? '' : ', deadline missed'));
  });
  var cursor = el(svg, 'line', {'class': 'cursor', y1: box.t, y2: box.b, stroke: '#212529',
                                'stroke-width': 1, 'stroke-dasharray': '4 3'});
  return {setCursor: function (t) {
    cursor.setAttribute('x1', X(t).toFixed(2));
    cursor.setAttribute('x2', X(t).toFixed(2));
    cursor.setAttribute('data-x', t);
  }};
}

function setupClosedLoop(ci, loop, section) {
  var select = section.querySelector('.run-select');
  loop.runs.forEach(function (run, n) {
    var option = document.createElement('option');
    option.value = n;
    var planned = run.replans.some(function (r) { return r.plan; });
    option.textContent = 'run ' + run.index + (run.aborted ? ' (aborted)' : '') +
                         (planned ? '' : ' (plans not recorded)');
    select.appendChild(option);
  });
  select.hidden = loop.runs.length < 2;
  latencyHistogram(section.querySelector('svg.latency-histogram'), loop.latencies,
                   loop.budget_ms);
  var info = section.querySelector('.replan-info');
  var st = {index: ci, horizon: loop.steps, dt: loop.dt};

  function drawRun(n) {
    var run = loop.runs[n];
    var road = drawRoad(section.querySelector('svg.topdown'), 'flinq-loop-clip-' + ci,
                        {players: loop.players, polylines: loop.polylines,
                         tracks: [{label: 'executed', paths: run.positions, dash: null,
                                   filled: true, status: run.aborted ? 'aborted' : 'completed'}],
                         extraStyles: [{label: 'planned at the latest replan', dash: PLAN_DASH}]});
    section.querySelector('svg.topdown g.references').setAttribute('opacity', 0.22);
    var executed = [], planned = [];
    loop.players.forEach(function (player, p) {
      executed.push(el(road.overlay, 'path', {'class': 'executed', stroke: playerColor(p),
                                              'stroke-width': 3, 'data-player': p}));
      planned.push(el(road.overlay, 'path', {'class': 'planned', stroke: playerColor(p),
                                             'stroke-width': 2, 'stroke-dasharray': PLAN_DASH,
                                             'data-player': p}));
    });
    var t0 = run.replans.length ? run.replans[0].t : 0;
    var t1 = t0 + loop.steps * loop.dt;
    var timed = [
      replanTimeline(section.querySelector('svg.timeline-latency'), run.replans, 'latency_ms',
                     {title: 'Latency per replan', ylabel: 'latency (ms)', line: loop.budget_ms,
                      t0: t0, t1: t1}),
      replanTimeline(section.querySelector('svg.timeline-iterations'), run.replans,
                     'iterations', {title: 'Iterations per replan', ylabel: 'iterations',
                                    line: null, t0: t0, t1: t1})];
    st.onStep = function (k) {
      placeRoad(road, k);
      var r = replanAt(run.replans, k), replan = r >= 0 ? run.replans[r] : null;
      loop.players.forEach(function (player, p) {
        executed[p].setAttribute('d', pathData(run.positions[p].slice(0, k + 1), road.X, road.Y));
        var plan = replan && replan.plan ? replan.plan[p] : [];
        planned[p].setAttribute('d', pathData(plan, road.X, road.Y));
        planned[p].setAttribute('data-replan', r);
      });
      info.textContent = !replan ? 'No replan before this step.' :
          'Replan ' + r + ' at t = ' + replan.t.toFixed(2) + ' s (step ' + replan.step + '): ' +
          replan.status + ', ' + fmt(replan.latency_ms) + ' ms, ' + replan.iterations +
          ' iterations' + (replan.deadline_met ? '' : ', deadline missed') +
          (replan.plan ? '.' : '; its plan was not recorded (flinq mpc --record-plans).');
      timed.forEach(function (plot) { plot.setCursor(t0 + k * loop.dt); });
    };
  }
  select.addEventListener('change', function () {
    drawRun(Number(select.value));
    setStep(st, st.step);
  });
  drawRun(0);
  loopStates[ci] = st;
  wirePlayback(st, section);
}
