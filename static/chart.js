// SVG line charts for training curves: nice ticks, several series, TensorBoard's smoothing (a
// debiased exponential moving average, with the raw series drawn faint behind), a moving average
// derived from another series, a hover read-out, and a summary for screen readers.
//
// Points arrive one by one while a job trains, thousands of them: `push` only stores and marks
// the chart dirty, and one requestAnimationFrame redraws it, drawing at most two points per pixel
// column of each series.

import { el, fmt, perFrame } from './ui.js';

const SVG_NS = 'http://www.w3.org/2000/svg';

/** Colour-blind-safe series colours (Okabe–Ito, darkened where needed for contrast on white). */
export const PALETTE = ['#0b5cad', '#d55e00', '#007f5f', '#b4457f', '#8a6d00', '#3d8fc7', '#6a3d9a', '#444c55'];

const svg = (tag, attrs = {}) => {
  const node = document.createElementNS(SVG_NS, tag);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, String(v));
  return node;
};

const escapeXml = (s) => String(s).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' })[c]);

/** Round tick positions covering [lo, hi] with about `count` intervals (steps of 1, 2 or 5 × 10ⁿ). */
function niceTicks(lo, hi, count) {
  if (!(hi > lo)) {
    const pad = Math.abs(lo) > 0 ? Math.abs(lo) * 0.1 : 1;
    lo -= pad;
    hi += pad;
  }
  const raw = (hi - lo) / Math.max(1, count);
  const mag = 10 ** Math.floor(Math.log10(raw));
  const norm = raw / mag;
  const step = (norm <= 1 ? 1 : norm <= 2 ? 2 : norm <= 5 ? 5 : 10) * mag;
  const start = Math.floor(lo / step + 1e-9) * step;
  const end = Math.ceil(hi / step - 1e-9) * step;
  const ticks = [];
  for (let v = start; v <= end + step * 1e-6; v += step) ticks.push(Math.abs(v) < step * 1e-9 ? 0 : v);
  return { ticks, lo: start, hi: end, step };
}

/** `text` in lines of at most `width` characters, broken between words. */
function wrapWords(text, width) {
  const lines = [];
  for (const word of String(text).split(/\s+/)) {
    const last = lines.length ? lines[lines.length - 1] : null;
    if (last !== null && (last + ' ' + word).length <= width) lines[lines.length - 1] = `${last} ${word}`;
    else lines.push(word);
  }
  return lines;
}

/** The index in sorted `xs` nearest to `x`. */
function nearestIndex(xs, x) {
  let lo = 0;
  let hi = xs.length - 1;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (xs[mid] < x) lo = mid;
    else hi = mid;
  }
  return Math.abs(xs[lo] - x) <= Math.abs(xs[hi] - x) ? lo : hi;
}

/** SVG path data of the points, at most two per pixel column (its min and max, in order). */
function pathData(xs, ys, sx, sy, columns) {
  let d = '';
  let pen = false;
  const emit = (i) => {
    d += `${pen ? 'L' : 'M'}${sx(xs[i]).toFixed(1)} ${sy(ys[i]).toFixed(1)}`;
    pen = true;
  };
  if (xs.length <= columns * 2) {
    for (let i = 0; i < xs.length; i += 1) {
      if (Number.isFinite(ys[i])) emit(i);
      else pen = false;
    }
    return d;
  }
  let col = NaN;
  let minI = -1;
  let maxI = -1;
  const flush = () => {
    if (minI < 0) return;
    const a = Math.min(minI, maxI);
    const b = Math.max(minI, maxI);
    emit(a);
    if (b !== a) emit(b);
    minI = -1;
  };
  for (let i = 0; i < xs.length; i += 1) {
    const y = ys[i];
    if (!Number.isFinite(y)) {
      flush();
      pen = false;
      continue;
    }
    const c = Math.round(sx(xs[i]));
    if (c !== col || minI < 0) {
      flush();
      col = c;
      minI = i;
      maxI = i;
    } else {
      if (y < ys[minI]) minI = i;
      if (y > ys[maxI]) maxI = i;
    }
  }
  flush();
  return d;
}

class Series {
  constructor(id, opts, index) {
    this.id = id;
    this.label = opts.label ?? id;
    this.color = opts.color ?? PALETTE[index % PALETTE.length];
    this.smooth = Boolean(opts.smooth);
    this.dash = Boolean(opts.dash);
    this.width = opts.width ?? 2;
    this.source = opts.movingAverageOf ?? null;
    this.window = opts.window ?? 100;
    this.xs = [];
    this.ys = [];
    this.sm = [];
    this.resetState();
  }

  resetState() {
    this.emaLast = 0;
    this.emaCount = 0;
    this.recent = [];
    this.recentSum = 0;
  }

  clear() {
    this.xs = [];
    this.ys = [];
    this.sm = [];
    this.resetState();
  }

  /** TensorBoard's smoothing: an EMA started at 0 and divided by (1 − wⁿ) to remove its bias. */
  smoothed(y, weight) {
    if (!Number.isFinite(y)) return y;
    this.emaLast = this.emaLast * weight + (1 - weight) * y;
    this.emaCount += 1;
    return this.emaLast / (1 - weight ** this.emaCount);
  }

  /** The mean of the last `window` finite values of the source, this one included. */
  averaged(y) {
    if (Number.isFinite(y)) {
      this.recent.push(y);
      this.recentSum += y;
      if (this.recent.length > this.window) this.recentSum -= this.recent.shift();
    }
    return this.recent.length ? this.recentSum / this.recent.length : NaN;
  }
}

export class LineChart {
  /**
   * @param {HTMLElement} parent where the chart's <figure> is appended
   * @param {object} o title, help (a sentence under the title), xLabel, xName (the x of one
   *   point, in the read-out), yLabel, height, smoothing (initial weight; null: no slider),
   *   guides ([{y, label}] dashed horizontal lines), emptyText
   */
  constructor(parent, o = {}) {
    this.title = o.title ?? '';
    this.xLabel = o.xLabel ?? 'passos';
    this.xName = o.xName ?? 'passo';
    this.yLabel = o.yLabel ?? '';
    this.height = o.height ?? 240;
    this.weight = o.smoothing ?? 0;
    this.guides = o.guides ?? [];
    this.emptyText = o.emptyText ?? 'Aguardando dados…';
    this.series = new Map();
    this.width = 0;
    this.schedule = perFrame(() => this.draw());
    this.hover = null; // the x under the pointer, in data units
    this.keyIndex = -1;

    this.svg = svg('svg', { role: 'img', tabindex: 0, 'data-points': 0, class: 'chart-svg' });
    this.svgTitle = svg('title');
    this.gAxes = svg('g', { class: 'axes' });
    this.gSeries = svg('g', { class: 'series' });
    this.gHover = svg('g', { class: 'hover', 'pointer-events': 'none' });
    this.svg.append(this.svgTitle, this.gAxes, this.gSeries, this.gHover);
    this.tooltip = el('div', { class: 'chart-tooltip', 'aria-hidden': 'true', hidden: true });
    this.legend = el('ul', { class: 'chart-legend' });

    const head = el('figcaption', { class: 'chart-head' }, el('span', { class: 'chart-title', text: this.title }));
    if (o.smoothing !== null && o.smoothing !== undefined) head.append(this.smoothingControl());
    this.body = el('div', { class: 'chart-body' }, this.svg, this.tooltip);
    this.element = el(
      'figure',
      { class: `chart ${o.className ?? ''}`.trim() },
      head,
      o.help ? el('p', { class: 'chart-help', text: o.help }) : null,
      this.body,
      this.legend,
    );
    parent.append(this.element);

    this.svg.addEventListener('pointermove', (e) => this.pointAt(e.clientX));
    this.svg.addEventListener('pointerdown', (e) => this.pointAt(e.clientX));
    this.svg.addEventListener('pointerleave', () => this.setHover(null));
    this.svg.addEventListener('keydown', (e) => this.onKey(e));
    this.svg.addEventListener('blur', () => this.setHover(null));
    this.svg.setAttribute('height', this.height);
    // Redrawing inside the observer's callback would resize what it observes within the same
    // frame; the next animation frame draws instead.
    new ResizeObserver((entries) => {
      const width = Math.floor(entries[0].contentRect.width);
      if (width !== this.width) {
        this.width = width;
        this.schedule();
      }
    }).observe(this.body);
    this.schedule();
  }

  smoothingControl() {
    const id = `smooth-${Math.random().toString(36).slice(2, 9)}`;
    const input = el('input', { id, type: 'range', min: 0, max: 0.99, step: 0.01, value: this.weight });
    const output = el('output', { for: id });
    const show = () => {
      output.textContent = new Intl.NumberFormat('pt-BR', { minimumFractionDigits: 2 }).format(this.weight);
    };
    input.addEventListener('input', () => {
      this.weight = Number(input.value);
      show();
      this.resmooth();
    });
    show();
    return el('label', { class: 'chart-smoothing', for: id }, 'Suavização', input, output);
  }

  addSeries(id, opts = {}) {
    if (this.series.has(id)) return;
    this.series.set(id, new Series(id, opts, this.series.size));
    this.renderLegend();
    this.schedule();
  }

  removeSeries(id) {
    if (!this.series.delete(id)) return;
    for (const s of [...this.series.values()]) if (s.source === id) this.series.delete(s.id);
    this.renderLegend();
    this.schedule();
  }

  /** Appends one point to series `id` (and to the moving averages derived from it). */
  push(id, x, y) {
    const s = this.series.get(id);
    if (!s || !Number.isFinite(x)) return;
    s.xs.push(x);
    s.ys.push(y);
    s.sm.push(s.smooth ? s.smoothed(y, this.weight) : y);
    for (const d of this.series.values()) {
      if (d.source !== id) continue;
      d.xs.push(x);
      const avg = d.averaged(y);
      d.ys.push(avg);
      d.sm.push(avg);
    }
    this.schedule();
  }

  extend(id, xs, ys) {
    for (let i = 0; i < xs.length; i += 1) this.push(id, xs[i], ys[i]);
  }

  /** Forgets every point, keeps the series. */
  clear() {
    for (const s of this.series.values()) s.clear();
    this.keyIndex = -1;
    this.schedule();
  }

  /** Drops the points past `x` (a resumed run starts again from its checkpoint). */
  truncateAfter(x) {
    const kept = new Map();
    for (const s of this.series.values()) {
      if (s.source) continue;
      const n = s.xs.findIndex((v) => v > x);
      if (n >= 0) kept.set(s.id, [s.xs.slice(0, n), s.ys.slice(0, n)]);
    }
    for (const [id, [xs, ys]] of kept) this.replace(id, xs, ys);
  }

  /** Sets the points of series `id` (and recomputes what derives from it). */
  replace(id, xs, ys) {
    const s = this.series.get(id);
    if (!s) return;
    s.clear();
    for (const d of this.series.values()) if (d.source === id) d.clear();
    this.extend(id, xs, ys);
  }

  resmooth() {
    for (const s of this.series.values()) {
      if (!s.smooth) continue;
      s.resetState();
      s.sm = s.ys.map((y) => s.smoothed(y, this.weight));
    }
    this.schedule();
  }

  /** Points of the largest series. */
  get pointCount() {
    let n = 0;
    for (const s of this.series.values()) n = Math.max(n, s.xs.length);
    return n;
  }

  renderLegend() {
    this.legend.replaceChildren(
      ...[...this.series.values()].map((s) =>
        el(
          'li',
          { dataset: { series: s.id } },
          el('span', { class: `swatch${s.dash ? ' dashed' : ''}`, style: `background:${s.color};color:${s.color}` }),
          s.label,
        ),
      ),
    );
    this.legend.hidden = this.series.size < 2;
  }

  /** The data extents, guides included (a limit line must stay in view). */
  extents() {
    let x0 = Infinity;
    let x1 = -Infinity;
    let y0 = Infinity;
    let y1 = -Infinity;
    for (const s of this.series.values()) {
      if (!s.xs.length) continue;
      x0 = Math.min(x0, s.xs[0]);
      x1 = Math.max(x1, s.xs[s.xs.length - 1]);
      for (const y of s.ys) {
        if (y < y0) y0 = y;
        if (y > y1) y1 = y;
      }
    }
    if (x0 === Infinity) return null;
    for (const g of this.guides) {
      y0 = Math.min(y0, g.y);
      y1 = Math.max(y1, g.y);
    }
    if (x0 >= 0) x0 = 0;
    if (!(x1 > x0)) x1 = x0 + 1;
    if (!Number.isFinite(y0)) {
      y0 = 0;
      y1 = 1;
    }
    return { x0, x1, y0, y1 };
  }

  draw() {
    const W = this.width;
    const H = this.height;
    if (!W) return;
    this.svg.setAttribute('viewBox', `0 0 ${W} ${H}`);
    this.svg.setAttribute('height', H);
    this.svg.dataset.points = String(this.pointCount);
    const ext = this.extents();
    this.summarise();
    if (!ext) {
      this.gSeries.replaceChildren();
      this.gHover.replaceChildren();
      // Wrapped to the chart's width: SVG text does not wrap by itself, and a phone is narrow.
      const lines = wrapWords(this.emptyText, Math.max(12, Math.floor((W - 24) / 7.5)));
      const y0 = H / 2 - ((lines.length - 1) * 18) / 2;
      const spans = lines.map((l, i) => `<tspan x="${W / 2}" y="${y0 + i * 18}">${escapeXml(l)}</tspan>`).join('');
      this.gAxes.innerHTML = `<text class="empty" text-anchor="middle">${spans}</text>`;
      this.scales = null;
      return;
    }
    const top = 10;
    const bottom = 36;
    const right = 14;
    const plotH = H - top - bottom;
    const yt = niceTicks(ext.y0, ext.y1, Math.max(2, Math.floor(plotH / 42)));
    // As many decimals as the tick step needs, so that neighbouring ticks never read the same.
    const decimals = Math.max(0, Math.min(8, -Math.floor(Math.log10(yt.step) + 1e-9)));
    const tickFormat = new Intl.NumberFormat('pt-BR', { minimumFractionDigits: decimals, maximumFractionDigits: decimals });
    const yText = yt.ticks.map((v) => tickFormat.format(v));
    const left = Math.max(...yText.map((t) => t.length)) * 6.6 + (this.yLabel ? 26 : 12);
    const plotW = Math.max(10, W - left - right);
    const xt = niceTicks(ext.x0, ext.x1, Math.max(2, Math.floor(plotW / 65)));
    const x0 = ext.x0;
    const x1 = ext.x1;
    const sx = (x) => left + ((x - x0) / (x1 - x0)) * plotW;
    const sy = (y) => top + (1 - (y - yt.lo) / (yt.hi - yt.lo)) * plotH;
    this.scales = { sx, sy, left, plotW, top, plotH, x0, x1 };

    let axes = '<g class="grid">';
    for (const v of yt.ticks) axes += `<line x1="${left}" x2="${left + plotW}" y1="${sy(v).toFixed(1)}" y2="${sy(v).toFixed(1)}"/>`;
    axes += '</g><g class="axis">';
    axes += `<line x1="${left}" x2="${left}" y1="${top}" y2="${top + plotH}"/><line x1="${left}" x2="${left + plotW}" y1="${top + plotH}" y2="${top + plotH}"/>`;
    yt.ticks.forEach((v, i) => {
      axes += `<text x="${left - 6}" y="${(sy(v) + 4).toFixed(1)}" text-anchor="end">${escapeXml(yText[i])}</text>`;
    });
    for (const v of xt.ticks) {
      if (v < x0 - 1e-9 || v > x1 + 1e-9) continue;
      const x = sx(v).toFixed(1);
      axes += `<line x1="${x}" x2="${x}" y1="${top + plotH}" y2="${top + plotH + 4}"/>`;
      axes += `<text x="${x}" y="${top + plotH + 16}" text-anchor="middle">${escapeXml(fmt.compact(v))}</text>`;
    }
    axes += `<text class="axis-label" x="${left + plotW / 2}" y="${H - 4}" text-anchor="middle">${escapeXml(this.xLabel)}</text>`;
    if (this.yLabel) {
      axes += `<text class="axis-label" transform="translate(12 ${top + plotH / 2}) rotate(-90)" text-anchor="middle">${escapeXml(this.yLabel)}</text>`;
    }
    axes += '</g>';
    for (const g of this.guides) {
      const y = sy(g.y).toFixed(1);
      axes += `<line class="guide" x1="${left}" x2="${left + plotW}" y1="${y}" y2="${y}"/>`;
      if (g.label) axes += `<text x="${left + plotW - 4}" y="${(sy(g.y) - 4).toFixed(1)}" text-anchor="end">${escapeXml(g.label)}</text>`;
    }
    this.gAxes.innerHTML = axes;

    const paths = [];
    for (const s of this.series.values()) {
      if (!s.xs.length) continue;
      const dash = s.dash ? '6 4' : 'none';
      if (s.smooth && this.weight > 0) {
        paths.push(svg('path', { d: pathData(s.xs, s.ys, sx, sy, plotW), fill: 'none', stroke: s.color, 'stroke-width': 1, 'stroke-opacity': 0.28 }));
        paths.push(svg('path', { d: pathData(s.xs, s.sm, sx, sy, plotW), fill: 'none', stroke: s.color, 'stroke-width': s.width, 'stroke-dasharray': dash }));
      } else {
        paths.push(svg('path', { d: pathData(s.xs, s.ys, sx, sy, plotW), fill: 'none', stroke: s.color, 'stroke-width': s.width, 'stroke-dasharray': dash }));
      }
      if (s.xs.length === 1) paths.push(svg('circle', { cx: sx(s.xs[0]), cy: sy(s.ys[0]), r: 3, fill: s.color }));
    }
    this.gSeries.replaceChildren(...paths);
    this.drawHover();
  }

  /** The screen reader's view: what the chart shows and its latest values. */
  summarise() {
    const parts = [];
    for (const s of this.series.values()) {
      if (!s.xs.length) continue;
      const i = s.xs.length - 1;
      const value = s.smooth && this.weight > 0 ? s.sm[i] : s.ys[i];
      parts.push(`${s.label}: ${fmt.num(value)} em ${this.xName} ${fmt.int(s.xs[i])}`);
    }
    const text = parts.length
      ? `${this.title}. ${fmt.int(this.pointCount)} pontos. Último valor — ${parts.join('; ')}.`
      : `${this.title}. ${this.emptyText}`;
    this.svgTitle.textContent = text;
    this.svg.setAttribute('aria-label', text);
  }

  pointAt(clientX) {
    if (!this.scales) return;
    const { left, plotW, x0, x1 } = this.scales;
    const px = clientX - this.svg.getBoundingClientRect().left;
    const t = Math.min(1, Math.max(0, (px - left) / plotW));
    this.setHover(x0 + t * (x1 - x0));
  }

  setHover(x) {
    this.hover = x;
    this.drawHover();
  }

  onKey(e) {
    const longest = [...this.series.values()].reduce((a, s) => (!a || s.xs.length > a.xs.length ? s : a), null);
    if (!longest || !longest.xs.length) return;
    const n = longest.xs.length;
    const step = e.shiftKey ? Math.max(1, Math.round(n / 20)) : 1;
    const current = this.keyIndex >= 0 && this.keyIndex < n ? this.keyIndex : n - 1;
    const next = { ArrowLeft: current - step, ArrowRight: current + step, Home: 0, End: n - 1 }[e.key];
    if (next === undefined) {
      if (e.key === 'Escape') this.setHover(null);
      return;
    }
    e.preventDefault();
    this.keyIndex = Math.min(n - 1, Math.max(0, next));
    this.setHover(longest.xs[this.keyIndex]);
  }

  drawHover() {
    if (this.hover === null || !this.scales) {
      this.gHover.replaceChildren();
      this.tooltip.hidden = true;
      return;
    }
    const { sx, sy, top, plotH } = this.scales;
    const withData = [...this.series.values()].filter((s) => s.xs.length);
    // Snap to the data point nearest the pointer, then read every series at that x.
    let snap = null;
    for (const s of withData) {
      const x = s.xs[nearestIndex(s.xs, this.hover)];
      if (snap === null || Math.abs(x - this.hover) < Math.abs(snap - this.hover)) snap = x;
    }
    if (snap === null) return;
    const marks = [svg('line', { class: 'hover-rule', x1: sx(snap), x2: sx(snap), y1: top, y2: top + plotH })];
    const rows = [];
    const smoothing = this.weight > 0;
    for (const s of withData) {
      const i = nearestIndex(s.xs, snap);
      const shown = s.smooth && smoothing ? s.sm[i] : s.ys[i];
      if (!Number.isFinite(shown)) continue;
      marks.push(svg('circle', { cx: sx(s.xs[i]), cy: sy(shown), r: 3.5, fill: s.color, stroke: '#fff', 'stroke-width': 1.5 }));
      const raw = s.smooth && smoothing ? ` <span class="muted-light">(bruto ${escapeXml(fmt.num(s.ys[i]))})</span>` : '';
      rows.push(`<div><span class="swatch" style="background:${s.color}"></span>${escapeXml(s.label)}: <strong>${escapeXml(fmt.num(shown))}</strong>${raw}</div>`);
    }
    this.gHover.replaceChildren(...marks);
    this.tooltip.innerHTML = `<div>${escapeXml(this.xName)} ${escapeXml(Number.isInteger(snap) ? fmt.int(snap) : fmt.num(snap))}</div>${rows.join('')}`;
    this.tooltip.hidden = false;
    const px = sx(snap);
    const width = this.tooltip.offsetWidth;
    const leftPos = px + 14 + width > this.width ? Math.max(0, px - 14 - width) : px + 14;
    this.tooltip.style.left = `${leftPos}px`;
  }
}
