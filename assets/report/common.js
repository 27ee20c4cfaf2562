// Shared by every section: data, colours, SVG elements, number formats, axes, playback.
var DATA = JSON.parse(document.getElementById('flinq-data').textContent);
var NS = document.querySelector('svg').namespaceURI;
var SOLVER_COLORS = {baseline: '#e8590c', flat: '#1971c2'};
var PLAYER_COLORS = ['#1b9e77', '#7570b3', '#e7298a', '#66a61e', '#e6ab02', '#a6761d',
                     '#17becf', '#666666'];
// Plasma, cut before its pale yellow end so that every colour reads on white.
var PLASMA = ['#0d0887', '#4c02a1', '#7e03a8', '#a92395', '#cc4778', '#e56b5d', '#f89441',
              '#fdb32f'];
var NA_COLOR = '#868e96';

function solverColor(name) { return SOLVER_COLORS[name] || '#495057'; }
function playerColor(i) { return PLAYER_COLORS[i % PLAYER_COLORS.length]; }
function solverLabel(name) {
  if (name === 'baseline') return 'baseline (nonlinear dynamics)';
  if (name === 'flat') return 'flat (feedback linearized, ours)';
  return name;
}

function el(parent, tag, attrs, text) {
  var e = document.createElementNS(NS, tag);
  if (attrs) for (var k in attrs) e.setAttribute(k, attrs[k]);
  if (text !== undefined) e.textContent = text;
  if (parent) parent.appendChild(e);
  return e;
}
function tooltip(e, text) { el(e, 'title', null, text); }

// Number formatting: 3 significant digits without exponent noise.
function fmt(v) {
  if (v === null || v === undefined || !isFinite(v)) return 'n/a';
  if (v === 0) return '0';
  var a = Math.abs(v);
  if (a >= 1e5 || a < 1e-4) return v.toExponential(1);
  return String(Number(v.toPrecision(3)));
}
function fmtFixed(v, step) {
  var decimals = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
  return v.toFixed(decimals);
}
function niceStep(span, count) {
  var raw = span / Math.max(1, count);
  var p = Math.pow(10, Math.floor(Math.log10(raw)));
  var m = raw / p;
  return (m < 1.5 ? 1 : m < 3 ? 2 : m < 7 ? 5 : 10) * p;
}
function ticks(lo, hi, count) {
  var step = niceStep(hi - lo, count), out = [];
  for (var v = Math.ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step) {
    out.push(Math.abs(v) < step * 1e-9 ? 0 : v);
  }
  return {values: out, step: step};
}
// A histogram's count axis up to ymax: integer ticks, and headroom above the highest bar
function fmtSeconds(t, dt) {
  var decimals = dt >= 0.1 - 1e-12 ? 1 : dt >= 0.01 - 1e-12 ? 2 : 3;
  return 't = ' + t.toFixed(decimals) + ' s';
}

// Frame, grid, tick labels and axis labels of a plot box {l, t, r, b} (pixels).
function drawAxes(svg, box, x, y, xt, yt, xlabel, ylabel, opts) {
  opts = opts || {};
  var grid = el(svg, 'g', {'class': 'grid', stroke: '#e9ecef', 'stroke-width': 1});
  var labels = el(svg, 'g', {'class': 'ticks'});
  if (xt) xt.values.forEach(function (v) {
    var px = x(v);
    if (px < box.l - 0.5 || px > box.r + 0.5) return;
    el(grid, 'line', {x1: px, x2: px, y1: box.t, y2: box.b});
    el(labels, 'line', {x1: px, x2: px, y1: box.b, y2: box.b + 4, stroke: '#495057'});
    el(labels, 'text', {x: px, y: box.b + 17, 'text-anchor': 'middle'},
       opts.xfmt ? opts.xfmt(v) : fmtFixed(v, xt.step));
  });
  if (yt) yt.values.forEach(function (v) {
    var py = y(v);
    if (py < box.t - 0.5 || py > box.b + 0.5) return;
    if (!opts.noYGrid) el(grid, 'line', {x1: box.l, x2: box.r, y1: py, y2: py});
    el(labels, 'line', {x1: box.l - 4, x2: box.l, y1: py, y2: py, stroke: '#495057'});
    el(labels, 'text', {x: box.l - 7, y: py + 4, 'text-anchor': 'end'},
       opts.yfmt ? opts.yfmt(v) : fmtFixed(v, yt.step));
  });
  el(svg, 'rect', {x: box.l, y: box.t, width: box.r - box.l, height: box.b - box.t,
                   fill: 'none', stroke: '#868e96'});
  el(svg, 'text', {'class': 'axis-label', x: (box.l + box.r) / 2, y: box.b + 36,
                   'text-anchor': 'middle'}, xlabel);
  var cy = (box.t + box.b) / 2, cx = box.l - (opts.ylabelOffset || 44);
  el(svg, 'text', {'class': 'axis-label', x: cx, y: cy, 'text-anchor': 'middle',
                   transform: 'rotate(-90 ' + cx + ' ' + cy + ')'}, ylabel);
}

function sized(svg, w, h) {
  svg.setAttribute('viewBox', '0 0 ' + w + ' ' + h);
  svg.setAttribute('width', w);
  svg.setAttribute('height', h);
  while (svg.firstChild) svg.removeChild(svg.firstChild);
}

// Polyline through the finite points; a null point splits the line.
function pathData(points, X, Y) {
  var d = '', pen = false;
  points.forEach(function (p) {
    if (!p) { pen = false; return; }
    d += (pen ? 'L' : 'M') + X(p[0]).toFixed(1) + ' ' + Y(p[1]).toFixed(1);
    pen = true;
  });
  return d;
}


function positionAt(path, k) {
  if (!path.length) return null;
  return path[Math.max(0, Math.min(path.length - 1, k))];
}


function place(node, pos, X, Y, dx, dy) {
  if (!pos) { node.setAttribute('visibility', 'hidden'); return; }
  node.setAttribute('visibility', 'visible');
  if (node.tagName === 'circle') {
    node.setAttribute('cx', X(pos[0]).toFixed(2));
    node.setAttribute('cy', Y(pos[1]).toFixed(2));
  } else {
    node.setAttribute('x', (X(pos[0]) + (dx || 0)).toFixed(2));
    node.setAttribute('y', (Y(pos[1]) + (dy || 0)).toFixed(2));
  }
}

// Name labels beside their markers, moved to another side of the marker when they would
// overlap a label placed before (sizes estimated from the 13px bold font).

// A section's time controls: the slider and the play button move st.step over
// [0, st.horizon], show the time and call st.onStep(k).
function setStep(st, k) {
  k = Math.max(0, Math.min(st.horizon, Math.round(Number(k) || 0)));
  st.step = k;
  st.slider.value = k;
  st.label.textContent = fmtSeconds(k * st.dt, st.dt);
  st.onStep(k);
}

function stopPlayback(st) {
  if (st.timer) clearInterval(st.timer);
  st.timer = null;
  st.play.textContent = '▶ play';
}

function wirePlayback(st, section) {
  st.step = 0;
  st.timer = null;
  st.slider = section.querySelector('.time-slider');
  st.label = section.querySelector('.time-label');
  st.play = section.querySelector('.play');
  st.slider.addEventListener('input', function () { setStep(st, st.slider.value); });
  st.play.addEventListener('click', function () {
    if (st.timer) { stopPlayback(st); return; }
    if (st.step >= st.horizon) setStep(st, 0);
    st.play.textContent = '❚❚ pause';
    st.timer = setInterval(function () {
      if (st.step >= st.horizon) { stopPlayback(st); return; }
      setStep(st, st.step + 1);
    }, Math.max(40, 1000 * st.dt));
  });
  setStep(st, 0);
}

function showError(e) {
  var pre = document.createElement('pre');
  pre.className = 'flinq-error';
  pre.textContent = 'report script error: ' + (e && e.stack ? e.stack : e);
  document.querySelector('main').insertBefore(pre, document.querySelector('main').firstChild);
}
