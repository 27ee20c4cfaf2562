// The top-down view of a game: lanes, each track's paths (a track is a solver's reference in a
// sweep, or a result file), a marker per player and track at time t, and the players' names.

// Line styles of tracks by solver: flat solid with filled markers, baseline dashed with hollow
// ones, any further track another dash pattern.
var EXTRA_DASHES = ['2 4', '12 4 3 4', '5 2'];
function trackStyles(solvers) {
  var used = {}, extra = 0;
  return solvers.map(function (name) {
    var first = !used[name];
    used[name] = true;
    if (first && name === 'flat') return {dash: null, filled: true};
    if (first && name === 'baseline') return {dash: '8 5', filled: false};
    return {dash: EXTRA_DASHES[extra++ % EXTRA_DASHES.length], filled: false};
  });
}

// Legend items laid out in rows that fit `width`: {kind: 'player' | 'style', x, ...}.
function roadLegend(view, width) {
  var rows = [[]], x = 0;
  view.players.forEach(function (player, p) {
    var name = player.name.length > 22 ? player.name.substr(0, 21) + '…' : player.name;
    var w = 40 + 7.5 * name.length;
    if (x + w > width && rows[rows.length - 1].length) { rows.push([]); x = 0; }
    rows[rows.length - 1].push({kind: 'player', p: p, name: name, x: x});
    x += w;
  });
  rows.push([]);
  x = 0;
  var styles = view.tracks.map(function (t) { return {label: t.label, dash: t.dash}; });
  styles.concat(view.extraStyles || []).forEach(function (s) {
    var label = s.label.length > 40 ? s.label.substr(0, 39) + '…' : s.label;
    var w = 60 + 7.2 * label.length;
    if (x + w > width && rows[rows.length - 1].length) { rows.push([]); x = 0; }
    rows[rows.length - 1].push({kind: 'style', label: label, dash: s.dash, x: x});
    x += w;
  });
  return rows;
}

// view: {players: [{name}], polylines: [{name, points}], tracks: [{label, paths, dash, filled,
// status}], extraStyles: [{label, dash}]}. Returns the scales, the markers and labels to place
// at each step (placeRoad), and a layer for overlays.
function drawRoad(svg, clipId, view) {
  var W = 640, left = 58, right = 12, top = 10;
  var pw = W - left - right;
  var pts = [];
  view.tracks.forEach(function (t) {
    t.paths.forEach(function (path) { path.forEach(function (p) { if (p) pts.push(p); }); });
  });
  var xmin, xmax, ymin, ymax;
  if (pts.length) {
    xmin = Math.min.apply(null, pts.map(function (p) { return p[0]; }));
    xmax = Math.max.apply(null, pts.map(function (p) { return p[0]; }));
    ymin = Math.min.apply(null, pts.map(function (p) { return p[1]; }));
    ymax = Math.max.apply(null, pts.map(function (p) { return p[1]; }));
  } else {
    xmin = ymin = -10; xmax = ymax = 10;
  }
  // Margin: a tenth of the larger extent, at least 3 m, so that players near the edge and
  // the lanes around them stay visible.
  var margin = Math.max(3, 0.1 * Math.max(xmax - xmin, ymax - ymin));
  xmin -= margin; xmax += margin; ymin -= margin; ymax += margin;
  // The plot's height follows the data's aspect ratio, within limits, to waste no space.
  var ph = Math.max(260, Math.min(720, pw * (ymax - ymin) / (xmax - xmin)));
  var legend = roadLegend(view, pw);
  var box = {l: left, t: top, r: left + pw, b: top + ph};
  var H = box.b + 48 + 20 * legend.length;
  sized(svg, W, H);
  // Equal axis scaling: one pixel is the same distance in x and y.
  var scale = Math.min(pw / (xmax - xmin), ph / (ymax - ymin));
  var cx = (xmin + xmax) / 2, cy = (ymin + ymax) / 2;
  xmin = cx - pw / 2 / scale; xmax = cx + pw / 2 / scale;
  ymin = cy - ph / 2 / scale; ymax = cy + ph / 2 / scale;
  var X = function (v) { return box.l + (v - xmin) * scale; };
  var Y = function (v) { return box.b - (v - ymin) * scale; };
  var tickCount = Math.max(pw, ph) / 70;
  var step = niceStep(Math.max(xmax - xmin, ymax - ymin), tickCount);
  var xt = ticks(xmin, xmax, (xmax - xmin) / step), yt = ticks(ymin, ymax, (ymax - ymin) / step);
  drawAxes(svg, box, X, Y, xt, yt, 'x (m)', 'y (m)');

  var clip = el(el(svg, 'defs'), 'clipPath', {id: clipId});
  el(clip, 'rect', {x: box.l, y: box.t, width: pw, height: ph});
  var plot = el(svg, 'g', {'clip-path': 'url(#' + clipId + ')'});
  var lanes = el(plot, 'g', {'class': 'lanes', fill: 'none', stroke: '#ced4da',
                             'stroke-width': 5, 'stroke-linejoin': 'round',
                             'stroke-linecap': 'round'});
  view.polylines.forEach(function (line) {
    tooltip(el(lanes, 'path', {d: pathData(line.points, X, Y)}), 'lane ' + line.name);
  });
  var refs = el(plot, 'g', {'class': 'references', fill: 'none', 'stroke-width': 2.5});
  view.tracks.forEach(function (t, n) {
    t.paths.forEach(function (path, p) {
      var attrs = {d: pathData(path, X, Y), stroke: playerColor(p), 'class': 'reference',
                   'data-track': n, 'data-player': p};
      if (t.dash) attrs['stroke-dasharray'] = t.dash;
      tooltip(el(refs, 'path', attrs),
              view.players[p].name + ': ' + t.label + ' (' + t.status + ')');
    });
  });
  var overlay = el(plot, 'g', {'class': 'run', fill: 'none', 'stroke-width': 2});
  var markerLayer = el(plot, 'g', {'class': 'markers'});
  var markers = [];
  view.tracks.forEach(function (t, n) {
    t.paths.forEach(function (path, p) {
      var c = el(markerLayer, 'circle', {
        'class': 'marker', r: 7, 'data-player': p, 'data-track': n,
        fill: t.filled ? playerColor(p) : '#fff', stroke: t.filled ? '#fff' : playerColor(p),
        'stroke-width': t.filled ? 1.5 : 2.5});
      tooltip(c, view.players[p].name + ' (' + t.label + ')');
      markers.push({node: c, path: path});
    });
  });
  // One name label per player, beside the marker of the last track drawn (flat if present).
  var labels = [];
  view.tracks[view.tracks.length - 1].paths.forEach(function (path, p) {
    var t = el(markerLayer, 'text', {'class': 'marker-label halo', 'font-size': 13,
                                     'font-weight': 600, fill: playerColor(p)},
               view.players[p].name);
    labels.push({node: t, path: path});
  });

  // Legend: players, then line styles.
  legend.forEach(function (row, r) {
    var ly = box.b + 58 + 20 * r;
    row.forEach(function (item) {
      var lx = box.l + item.x;
      if (item.kind === 'player') {
        var color = playerColor(item.p);
        el(svg, 'line', {x1: lx, x2: lx + 22, y1: ly - 4, y2: ly - 4, stroke: color,
                         'stroke-width': 3});
        el(svg, 'circle', {cx: lx + 11, cy: ly - 4, r: 5, fill: color});
        tooltip(el(svg, 'text', {x: lx + 28, y: ly}, item.name), view.players[item.p].name);
      } else {
        var attrs = {x1: lx, x2: lx + 34, y1: ly - 4, y2: ly - 4, stroke: '#343a40',
                     'stroke-width': 2.5, 'stroke-linecap': 'round'};
        if (item.dash) attrs['stroke-dasharray'] = item.dash;
        el(svg, 'line', attrs);
        el(svg, 'text', {x: lx + 40, y: ly}, item.label);
      }
    });
  });
  return {X: X, Y: Y, markers: markers, labels: labels, overlay: overlay};
}

// Name labels beside their markers, moved to another side of the marker when they would
// overlap a label placed before (sizes estimated from the 13px bold font).
function placeLabels(road, k) {
  var placed = [];
  road.labels.forEach(function (m) {
    var pos = positionAt(m.path, k);
    if (!pos) { m.node.setAttribute('visibility', 'hidden'); return; }
    var x = road.X(pos[0]), y = road.Y(pos[1]);
    var w = 8 * m.node.textContent.length, h = 14, pad = 3;
    // Baseline offsets: centred above, centred below, right, left of the marker.
    var candidates = [[-w / 2, -11], [-w / 2, 23], [11, 5], [-11 - w, 5]];
    var choice = candidates[0];
    for (var c = 0; c < candidates.length; ++c) {
      var bx = x + candidates[c][0], by = y + candidates[c][1] - h;
      var clash = placed.some(function (b) {
        return bx < b.x + b.w + pad && b.x < bx + w + pad && by < b.y + b.h + pad &&
               b.y < by + h + pad;
      });
      if (!clash) { choice = candidates[c]; break; }
    }
    placed.push({x: x + choice[0], y: y + choice[1] - h, w: w, h: h});
    place(m.node, pos, road.X, road.Y, choice[0], choice[1]);
  });
}

// Every marker and label at step k.
function placeRoad(road, k) {
  road.markers.forEach(function (m) { place(m.node, positionAt(m.path, k), road.X, road.Y); });
  placeLabels(road, k);
}
