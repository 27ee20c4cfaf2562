// Line plots over time or iterations, with a legend, an optional logarithmic y axis and a time
// cursor; and the convergence view (costs, step size, trajectory change, stationarity).

var PAIR_COLORS = ['#495057', '#c2255c', '#5f3dc4', '#2b8a3e', '#e67700', '#0b7285'];

// Legend items {label, color, dash} laid out in rows that fit `width`.
function legendRows(items, width) {
  var rows = [[]], x = 0;
  items.forEach(function (item) {
    var label = item.label.length > 34 ? item.label.substr(0, 33) + '…' : item.label;
    var w = 36 + 6.8 * label.length;
    if (x + w > width && rows[rows.length - 1].length) { rows.push([]); x = 0; }
    rows[rows.length - 1].push({label: label, color: item.color, dash: item.dash, x: x});
    x += w;
  });
  return rows[0].length ? rows : [];
}

// opts: {title, xlabel, ylabel, series: [{label, color, dash, xs, values}], legend: [items],
// log: true | false | 'auto' (logarithmic when every value is positive and they span more
// than a decade), cursor: true, integerX: true (whole-number ticks), width, height}. Null values break a line. Returns
// {setCursor(x), log}.
function linePlot(svg, opts) {
  var W = opts.width || 560, H0 = opts.height || 250;
  var legend = legendRows(opts.legend || [], W - 80);
  var H = H0 + 18 * legend.length;
  var box = {l: 66, t: 30 + 18 * legend.length, r: W - 14, b: H - 46};
  sized(svg, W, H);
  svg.setAttribute('data-title', opts.title);
  el(svg, 'text', {'class': 'title', x: box.l, y: 16}, opts.title);
  legend.forEach(function (row, r) {
    var ly = 34 + 18 * r;
    row.forEach(function (item) {
      var lx = box.l + item.x, attrs = {x1: lx, x2: lx + 26, y1: ly - 4, y2: ly - 4,
                                         stroke: item.color, 'stroke-width': 2.5};
      if (item.dash) attrs['stroke-dasharray'] = item.dash;
      el(svg, 'line', attrs);
      el(svg, 'text', {x: lx + 31, y: ly}, item.label);
    });
  });
  var xs = [], ys = [];
  opts.series.forEach(function (s) {
    s.values.forEach(function (v, i) {
      if (v === null || !isFinite(v)) return;
      xs.push(s.xs[i]);
      ys.push(v);
    });
  });
  if (!ys.length) {
    drawAxes(svg, box, function () { return 0; }, function () { return 0; }, null, null,
             opts.xlabel, opts.ylabel);
    el(svg, 'text', {'class': 'no-data', x: (box.l + box.r) / 2, y: (box.t + box.b) / 2,
                     'text-anchor': 'middle'}, 'no data');
    return {setCursor: function () {}, log: false};
  }
  var xmin = Math.min.apply(null, xs), xmax = Math.max.apply(null, xs);
  if (xmax - xmin < 1e-12) { xmin -= 0.5; xmax += 0.5; }
  var ymin = Math.min.apply(null, ys), ymax = Math.max.apply(null, ys);
  var log = opts.log === 'auto' ? ymin > 0 && ymax / ymin > 10 : !!opts.log && ymin > 0;
  var X = function (v) { return box.l + (v - xmin) / (xmax - xmin) * (box.r - box.l); };
  var Y, yt;
  if (log) {
    var lo = Math.floor(Math.log10(ymin) + 1e-9), hi = Math.ceil(Math.log10(ymax) - 1e-9);
    if (hi <= lo) hi = lo + 1;
    Y = function (v) {
      return v > 0 ? box.b - (Math.log10(v) - lo) / (hi - lo) * (box.b - box.t) : NaN;
    };
    var every = Math.max(1, Math.ceil((hi - lo) / 6)), decades = [];
    for (var d = lo; d <= hi; d += every) decades.push(Math.pow(10, d));
    yt = {values: decades, step: 1};
  } else {
    if (ymax - ymin < 1e-12 * Math.max(1, Math.abs(ymax))) {
      ymin -= Math.max(0.5, Math.abs(ymin) * 0.1);
      ymax += Math.max(0.5, Math.abs(ymax) * 0.1);
    }
    var pad = 0.05 * (ymax - ymin);
    ymin -= pad; ymax += pad;
    Y = function (v) { return box.b - (v - ymin) / (ymax - ymin) * (box.b - box.t); };
    yt = ticks(ymin, ymax, 5);
  }
  var xt = ticks(xmin, xmax, 6);
  if (opts.integerX && xt.step < 1) {  // iterations: whole numbers only
    xt = {values: [], step: 1};
    for (var xi = Math.ceil(xmin); xi <= xmax; ++xi) xt.values.push(xi);
  }
  drawAxes(svg, box, X, Y, xt, yt, opts.xlabel, opts.ylabel + (log ? ', logarithmic' : ''),
           {yfmt: log ? decade : null, ylabelOffset: 54});
  var lines = el(svg, 'g', {'class': 'series', fill: 'none', 'stroke-width': 2});
  opts.series.forEach(function (s) {
    var points = s.values.map(function (v, i) {
      return v === null || !isFinite(v) || (log && !(v > 0)) ? null : [s.xs[i], v];
    });
    var attrs = {d: pathData(points, X, Y), stroke: s.color, 'class': 'line',
                 'data-label': s.label};
    if (s.dash) attrs['stroke-dasharray'] = s.dash;
    tooltip(el(lines, 'path', attrs), s.label);
    // Few points (a short log): mark each, so that a single iteration still shows.
    if (points.length <= 40) {
      points.forEach(function (p) {
        if (p) el(lines, 'circle', {cx: X(p[0]).toFixed(1), cy: Y(p[1]).toFixed(1), r: 2.2,
                                    fill: s.color, stroke: 'none'});
      });
    }
  });
  var cursor = opts.cursor ? el(svg, 'line', {'class': 'cursor', y1: box.t, y2: box.b,
                                              stroke: '#212529', 'stroke-width': 1,
                                              'stroke-dasharray': '4 3'}) : null;
  return {
    log: log,
    setCursor: function (x) {
      if (!cursor) return;
      var px = X(x).toFixed(2);
      cursor.setAttribute('x1', px);
      cursor.setAttribute('x2', px);
      cursor.setAttribute('data-x', x);
    }
  };
}

// A log axis' tick 10^d: short, so that the axis label beside it stays clear.
function decade(v) {
  var d = Math.round(Math.log10(v));
  return d >= -2 && d <= 3 ? fmt(v) : '1e' + d;
}

// An empty SVG for a plot, appended to `container`.
function plotSvg(container, cls) {
  var svg = el(container, 'svg', {'class': cls, role: 'img'});
  return svg;
}

// entries: [{label, dash, color, log: {iteration, costs[p][n], step[n], change[n],
// stationarity: null or [series][n]}}], one per solve; players: [{name}].
function drawConvergence(container, players, entries) {
  if (!container) return;
  var withLog = entries.filter(function (e) { return e.log && e.log.iteration.length; });
  if (!withLog.length) {
    var p = document.createElement('p');
    p.className = 'note no-log';
    p.textContent = 'No per-iteration log in ' + (entries.length > 1 ? 'these solves.' :
                                                                         'this solve.');
    container.appendChild(p);
    return;
  }
  var styleLegend = withLog.map(function (e) {
    return {label: e.label, color: '#343a40', dash: e.dash};
  });
  var playerLegend = players.map(function (pl, i) {
    return {label: pl.name, color: playerColor(i)};
  });
  function perPlayer(key) {
    var series = [];
    withLog.forEach(function (e) {
      var all = e.log[key];
      if (!all) return;
      all.forEach(function (values, i) {
        var one = all.length === 1 && players.length !== 1;
        series.push({label: (one ? '' : players[i].name + ', ') + e.label,
                     color: one ? e.color : playerColor(i), dash: e.dash,
                     xs: e.log.iteration, values: values});
      });
    });
    return series;
  }
  function perSolve(key) {
    return withLog.map(function (e) {
      return {label: e.label, color: e.color, dash: e.dash, xs: e.log.iteration,
              values: e.log[key]};
    });
  }
  var solveLegend = withLog.map(function (e) {
    return {label: e.label, color: e.color, dash: e.dash};
  });
  linePlot(plotSvg(container, 'convergence-costs'),
           {title: 'Costs', xlabel: 'iteration', integerX: true, ylabel: 'cost J_i', log: 'auto',
            series: perPlayer('costs'), legend: playerLegend.concat(styleLegend)});
  linePlot(plotSvg(container, 'convergence-step'),
           {title: 'Step size accepted by the line search', xlabel: 'iteration', integerX: true,
            ylabel: 'step size', log: false, series: perSolve('step'), legend: solveLegend});
  linePlot(plotSvg(container, 'convergence-change'),
           {title: 'Trajectory change', xlabel: 'iteration', integerX: true, ylabel: 'max change (m)',
            log: 'auto', series: perSolve('change'), legend: solveLegend});
  if (withLog.some(function (e) { return e.log.stationarity; })) {
    linePlot(plotSvg(container, 'convergence-stationarity'),
             {title: 'Stationarity', xlabel: 'iteration', integerX: true, ylabel: 'stationarity', log: 'auto',
              series: perPlayer('stationarity'), legend: playerLegend.concat(styleLegend)});
  }
}
