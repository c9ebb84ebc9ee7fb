// Canvas views of the envs' `render_state`: CartPole as Gymnasium draws it, and the 2-D robot in
// its arena (goal, success circle, the episode's trail, obstacles and LIDAR rays when the env
// sends them). The canvases follow their CSS size at the screen's pixel density. How to draw an
// env, and the limits the pictures mark, come from its layout (static/env-layout.js).

import { el, fmt, perFrame } from './ui.js';
import { PALETTE } from './chart.js';
import { limitOf, viewOf } from './env-layout.js';

/**
 * Gymnasium's CartPole picture, in metres: its 600 px screen shows 4.8 m, the cart is 50 × 30 px,
 * the pole 10 × 125 px. (The limits the picture marks are the env's.)
 */
const CARTPOLE = {
  screenWidth: 4.8,
  cartWidth: 0.4,
  cartHeight: 0.24,
  poleWidth: 0.08,
  poleLength: 1.0,
  // Slightly wider than Gymnasium's 4.8 m, so that the track's limits are inside the picture.
  viewMargin: 0.3,
  trackFromBottom: 0.25,
};

const degrees = (rad) => (rad * 180) / Math.PI;

/** A canvas kept at its CSS size × devicePixelRatio, repainted (once per frame at most) on demand. */
class Surface {
  constructor(canvas, paint) {
    this.canvas = canvas;
    this.ctx = canvas.getContext('2d');
    this.paint = paint;
    this.schedule = perFrame(() => this.repaint());
    new ResizeObserver(() => this.schedule()).observe(canvas);
  }

  repaint() {
    const { canvas, ctx } = this;
    const w = canvas.clientWidth;
    const h = canvas.clientHeight;
    if (!w || !h) return;
    const dpr = window.devicePixelRatio || 1;
    const pw = Math.round(w * dpr);
    const ph = Math.round(h * dpr);
    if (canvas.width !== pw || canvas.height !== ph) {
      canvas.width = pw;
      canvas.height = ph;
    }
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.clearRect(0, 0, w, h);
    this.paint(ctx, w, h);
  }
}

// ---- CartPole ------------------------------------------------------------------------------

/** CartPole's limits from the env's layout: where the track ends (m), how far the pole may lean (rad). */
function cartLimits(env) {
  return { x: limitOf(env, 'x_threshold')?.value ?? NaN, theta: limitOf(env, 'theta_threshold')?.value ?? NaN };
}

function drawCartPole(ctx, w, h, state, env) {
  const c = CARTPOLE;
  const limits = cartLimits(env);
  const track = Number.isFinite(limits.x) ? 2 * limits.x : c.screenWidth;
  const scale = w / (track + 2 * c.viewMargin);
  const X = (x) => w / 2 + x * scale;
  const trackY = h * (1 - c.trackFromBottom);
  ctx.fillStyle = '#fff';
  ctx.fillRect(0, 0, w, h);

  // The limits: past them the episode ends.
  ctx.save();
  ctx.strokeStyle = '#b3261e';
  ctx.fillStyle = '#b3261e';
  ctx.setLineDash([5, 4]);
  ctx.lineWidth = 1.5;
  ctx.font = '12px system-ui, sans-serif';
  for (const sign of Number.isFinite(limits.x) ? [-1, 1] : []) {
    const x = X(sign * limits.x);
    ctx.beginPath();
    ctx.moveTo(x, trackY - 1.5 * scale * c.poleLength);
    ctx.lineTo(x, trackY + 14);
    ctx.stroke();
    ctx.textAlign = sign < 0 ? 'left' : 'right';
    ctx.fillText(`${sign < 0 ? '−' : '+'}${fmt.num(limits.x)} m`, x + sign * -4, trackY + 28);
  }
  ctx.restore();

  ctx.strokeStyle = '#000';
  ctx.lineWidth = 1;
  ctx.beginPath();
  ctx.moveTo(0, trackY);
  ctx.lineTo(w, trackY);
  ctx.stroke();

  const x = state ? state.x : 0;
  const theta = state ? state.theta : 0;
  const cartX = X(x);
  const axleY = trackY - (c.cartHeight / 4) * scale;
  ctx.save();
  if (!state) ctx.globalAlpha = 0.3;
  // The wedge the pole must stay in, around its pivot.
  ctx.save();
  ctx.strokeStyle = 'rgba(179, 38, 30, 0.35)';
  ctx.setLineDash([3, 4]);
  for (const sign of Number.isFinite(limits.theta) ? [-1, 1] : []) {
    ctx.beginPath();
    ctx.moveTo(cartX, axleY);
    ctx.lineTo(cartX + Math.sin(sign * limits.theta) * c.poleLength * scale, axleY - Math.cos(limits.theta) * c.poleLength * scale);
    ctx.stroke();
  }
  ctx.restore();
  ctx.fillStyle = '#000';
  ctx.fillRect(cartX - (c.cartWidth / 2) * scale, trackY - (c.cartHeight / 2) * scale, c.cartWidth * scale, c.cartHeight * scale);
  ctx.translate(cartX, axleY);
  // Positive θ leans the pole to the right, as in Gymnasium; canvas angles turn clockwise.
  ctx.rotate(theta);
  const pw = c.poleWidth * scale;
  ctx.fillStyle = 'rgb(202, 152, 101)';
  ctx.fillRect(-pw / 2, -(c.poleLength * scale - pw / 2), pw, c.poleLength * scale);
  ctx.fillStyle = 'rgb(129, 132, 203)';
  ctx.beginPath();
  ctx.arc(0, 0, pw / 2, 0, 2 * Math.PI);
  ctx.fill();
  ctx.restore();
}

function describeCartPole(state, env) {
  const limits = cartLimits(env);
  return `Carrinho em x = ${fmt.num(state.x, 2)} m (limite ±${fmt.num(limits.x)} m), haste inclinada ${fmt.num(degrees(state.theta), 2)}° da vertical (limite ±${fmt.num(degrees(limits.theta), 2)}°).`;
}

// ---- The robot's arena -----------------------------------------------------------------------

/**
 * World (metres, y up) to canvas (pixels, y down): the square of side `span` around `center`
 * in view; by default the whole arena.
 */
function arenaView(w, h, arena, center = [0, 0], span = 2 * arena) {
  const margin = 12;
  const scale = (Math.min(w, h) - 2 * margin) / span;
  return { scale, arena, X: (x) => w / 2 + (x - center[0]) * scale, Y: (y) => h / 2 - (y - center[1]) * scale };
}

/** The view of everything the trajectories visit (goals included), with a margin, inside the arena. */
function fitView(w, h, trajectories) {
  const arena = trajectories[0]?.states[0]?.arena ?? 10;
  let x0 = Infinity;
  let x1 = -Infinity;
  let y0 = Infinity;
  let y1 = -Infinity;
  const take = (x, y) => {
    x0 = Math.min(x0, x);
    x1 = Math.max(x1, x);
    y0 = Math.min(y0, y);
    y1 = Math.max(y1, y);
  };
  for (const t of trajectories) {
    for (const s of t.states) take(s.x, s.y);
    const g = t.states[0].goal;
    if (Array.isArray(g)) take(g[0], g[1]);
  }
  if (x0 === Infinity) return arenaView(w, h, arena);
  const span = Math.min(2 * arena + 1, Math.max(4, x1 - x0, y1 - y0) + 2);
  return arenaView(w, h, arena, [(x0 + x1) / 2, (y0 + y1) / 2], span);
}

function drawArena(ctx, w, h, v) {
  ctx.fillStyle = '#fff';
  ctx.fillRect(0, 0, w, h);
  const a = v.arena;
  ctx.lineWidth = 1;
  for (let m = -Math.floor(a); m <= a; m += 1) {
    ctx.strokeStyle = m === 0 ? '#b8c1ca' : m % 5 === 0 ? '#d5dbe1' : '#eef1f4';
    ctx.beginPath();
    ctx.moveTo(v.X(m), v.Y(-a));
    ctx.lineTo(v.X(m), v.Y(a));
    ctx.moveTo(v.X(-a), v.Y(m));
    ctx.lineTo(v.X(a), v.Y(m));
    ctx.stroke();
  }
  ctx.strokeStyle = '#5d6873';
  ctx.lineWidth = 2;
  ctx.strokeRect(v.X(-a), v.Y(a), 2 * a * v.scale, 2 * a * v.scale);
}

function star(ctx, cx, cy, outer, inner) {
  ctx.beginPath();
  for (let i = 0; i < 10; i += 1) {
    const r = i % 2 ? inner : outer;
    const angle = -Math.PI / 2 + (i * Math.PI) / 5;
    ctx.lineTo(cx + r * Math.cos(angle), cy + r * Math.sin(angle));
  }
  ctx.closePath();
}

function drawGoal(ctx, v, goal, radius, starColor = '#f2a900') {
  const [gx, gy] = goal;
  ctx.save();
  ctx.fillStyle = 'rgba(30, 123, 52, 0.12)';
  ctx.strokeStyle = '#1e7b34';
  ctx.setLineDash([4, 3]);
  ctx.lineWidth = 1.5;
  ctx.beginPath();
  ctx.arc(v.X(gx), v.Y(gy), Math.max(4, radius * v.scale), 0, 2 * Math.PI);
  ctx.fill();
  ctx.stroke();
  ctx.setLineDash([]);
  const size = Math.max(7, 0.35 * v.scale);
  star(ctx, v.X(gx), v.Y(gy), size, size * 0.45);
  ctx.fillStyle = starColor;
  ctx.strokeStyle = '#5c4100';
  ctx.lineWidth = 1;
  ctx.fill();
  ctx.stroke();
  ctx.restore();
}

function drawObstacles(ctx, v, obstacles) {
  ctx.save();
  ctx.fillStyle = '#8a96a3';
  ctx.strokeStyle = '#4f5863';
  for (const o of obstacles || []) {
    ctx.beginPath();
    if (o.type === 'circle') ctx.arc(v.X(o.x), v.Y(o.y), o.r * v.scale, 0, 2 * Math.PI);
    else if (o.type === 'box') ctx.rect(v.X(o.x - o.w / 2), v.Y(o.y + o.h / 2), o.w * v.scale, o.h * v.scale);
    ctx.fill();
    ctx.stroke();
  }
  ctx.restore();
}

function drawLidar(ctx, v, s) {
  const l = s.lidar;
  if (!l || !Array.isArray(l.ranges)) return;
  ctx.save();
  ctx.lineWidth = 1;
  l.ranges.forEach((range, i) => {
    const hit = Number.isFinite(range) && range < l.range_max;
    const r = hit ? range : l.range_max;
    const angle = s.theta + l.angle_min + i * l.angle_increment;
    const ex = s.x + r * Math.cos(angle);
    const ey = s.y + r * Math.sin(angle);
    ctx.strokeStyle = hit ? 'rgba(213, 94, 0, 0.55)' : 'rgba(27, 31, 36, 0.1)';
    ctx.beginPath();
    ctx.moveTo(v.X(s.x), v.Y(s.y));
    ctx.lineTo(v.X(ex), v.Y(ey));
    ctx.stroke();
    if (hit) {
      ctx.fillStyle = '#d55e00';
      ctx.fillRect(v.X(ex) - 1.5, v.Y(ey) - 1.5, 3, 3);
    }
  });
  ctx.restore();
}

function drawTrail(ctx, v, trail, color) {
  ctx.save();
  ctx.strokeStyle = color;
  ctx.lineWidth = 2;
  ctx.lineCap = 'round';
  for (let i = 1; i < trail.length; i += 1) {
    // Older steps fade: the newest is solid, the first nearly gone.
    ctx.globalAlpha = 0.12 + 0.8 * (i / trail.length);
    ctx.beginPath();
    ctx.moveTo(v.X(trail[i - 1][0]), v.Y(trail[i - 1][1]));
    ctx.lineTo(v.X(trail[i][0]), v.Y(trail[i][1]));
    ctx.stroke();
  }
  ctx.restore();
}

function drawRobot(ctx, v, s) {
  const r = Math.max(8, 0.3 * v.scale);
  const cx = v.X(s.x);
  const cy = v.Y(s.y);
  ctx.save();
  ctx.fillStyle = '#0b5cad';
  ctx.strokeStyle = '#fff';
  ctx.lineWidth = 2;
  ctx.beginPath();
  ctx.arc(cx, cy, r, 0, 2 * Math.PI);
  ctx.fill();
  ctx.stroke();
  // The heading: world angles turn counter-clockwise, canvas y points down.
  ctx.beginPath();
  ctx.moveTo(cx, cy);
  ctx.lineTo(cx + 1.7 * r * Math.cos(s.theta), cy - 1.7 * r * Math.sin(s.theta));
  ctx.strokeStyle = '#0b5cad';
  ctx.lineWidth = 3;
  ctx.stroke();
  ctx.beginPath();
  ctx.moveTo(cx, cy);
  ctx.lineTo(cx + 0.9 * r * Math.cos(s.theta), cy - 0.9 * r * Math.sin(s.theta));
  ctx.strokeStyle = '#fff';
  ctx.lineWidth = 2;
  ctx.stroke();
  ctx.restore();
}

function describeRobot(s) {
  let text = `Robô em (${fmt.num(s.x, 2)}; ${fmt.num(s.y, 2)}) m, direção ${fmt.num(degrees(s.theta), 2)}°`;
  if (Array.isArray(s.goal)) {
    const d = Math.hypot(s.goal[0] - s.x, s.goal[1] - s.y);
    text += `; objetivo em (${fmt.num(s.goal[0], 2)}; ${fmt.num(s.goal[1], 2)}), a ${fmt.num(d, 2)} m`;
  }
  return `${text}.`;
}

// ---- The live view -------------------------------------------------------------------------

/**
 * An env's picture: a canvas that draws one `render_state` at a time (CartPole, or the robot with
 * the trail of its episode). Fed frame by frame while a job trains (`push`), or a recorded episode
 * at one of its steps (`showStep`). `env` is the env's entry of GET /api/envs.
 */
export class EnvView {
  constructor(parent, { env }) {
    this.canvas = el('canvas', { role: 'img', tabindex: 0, class: 'env-canvas', 'data-frames': 0 });
    this.caption = el('figcaption', { class: 'env-caption' });
    this.element = el('figure', { class: 'env-view' }, this.canvas, this.caption);
    parent.append(this.element);
    this.surface = new Surface(this.canvas, (ctx, w, h) => this.paint(ctx, w, h));
    this.setEnv(env);
  }

  setEnv(env) {
    this.env = env;
    this.kind = viewOf(env);
    this.reset();
  }

  reset() {
    this.frames = 0;
    this.state = null;
    this.trail = [];
    this.episode = null;
    this.element.dataset.kind = this.kind;
    this.canvas.dataset.frames = '0';
    this.caption.textContent = 'A animação começa junto com o treino: um episódio jogado pela política atual.';
    this.canvas.setAttribute('aria-label', `Animação do ambiente, ainda sem quadros. ${this.caption.textContent}`);
    this.surface.schedule();
  }

  /** What the state shows, in words (for the canvas's label). */
  describe(state) {
    return this.kind === 'robot' ? describeRobot(state) : describeCartPole(state, this.env);
  }

  /**
   * Shows `state` with `caption`; `trail` is the robot's path so far ([x, y] pairs); `fit`, a
   * whole episode's states, zooms in on the part of the arena it visits.
   */
  draw(state, caption, trail, fit = null) {
    this.fit = fit;
    this.state = state;
    this.trail = trail;
    this.frames += 1;
    this.canvas.dataset.frames = String(this.frames);
    this.caption.textContent = caption;
    this.canvas.setAttribute('aria-label', `${caption}. ${this.describe(state)}`);
    this.surface.schedule();
  }

  /** One `frame` event while a job trains: `{num_timesteps, episode, step, state}`. */
  push(frame, caption) {
    if (!frame.state || typeof frame.state !== 'object') return;
    if (frame.episode !== this.episode || frame.step === 0) {
      this.trail = [];
      this.episode = frame.episode;
    }
    if (this.kind === 'robot') this.trail.push([frame.state.x, frame.state.y]);
    this.draw(
      frame.state,
      caption ?? `Política atual (o treino está no passo ${fmt.int(frame.num_timesteps)}) · episódio ${fmt.int(frame.episode + 1)}, passo ${fmt.int(frame.step)}`,
      this.trail,
    );
  }

  /** Step `k` of a recorded episode's `states`, with the trail up to it, zoomed on the episode. */
  showStep(states, k, caption) {
    const trail = this.kind === 'robot' ? states.slice(0, k + 1).map((s) => [s.x, s.y]) : [];
    this.draw(states[k], caption, trail, states);
  }

  paint(ctx, w, h) {
    if (this.kind === 'cartpole') {
      drawCartPole(ctx, w, h, this.state, this.env);
      return;
    }
    const s = this.state;
    const v = this.fit ? fitView(w, h, [{ states: this.fit }]) : arenaView(w, h, s?.arena ?? 10);
    drawArena(ctx, w, h, v);
    if (!s) return;
    drawObstacles(ctx, v, s.obstacles);
    if (Array.isArray(s.goal)) drawGoal(ctx, v, s.goal, s.goal_radius ?? 0.3);
    drawTrail(ctx, v, this.trail, '#0b5cad');
    drawLidar(ctx, v, s);
    drawRobot(ctx, v, s);
  }
}

/** Evaluation episodes of the robot, on one arena: start ○, end ■, each episode's goal ★. */
export class TrajectoryView {
  constructor(parent, { title }) {
    this.canvas = el('canvas', { role: 'img', tabindex: 0, class: 'trajectory-canvas' });
    this.legend = el('ul', { class: 'traj-legend' });
    this.element = el(
      'figure',
      { class: 'env-view', dataset: { kind: 'robot' } },
      el('figcaption', { text: title }),
      this.canvas,
      this.legend,
      el('p', { class: 'chart-help', text: '○ início · ■ fim · ★ objetivo, com o círculo de sucesso' }),
    );
    parent.append(this.element);
    this.trajectories = [];
    this.surface = new Surface(this.canvas, (ctx, w, h) => this.paint(ctx, w, h));
  }

  /** `[{seed, return, success, states: [render_state…]}]`. */
  set(trajectories) {
    this.trajectories = trajectories.filter((t) => t.states?.length && Array.isArray(t.states[0].goal));
    this.legend.replaceChildren(
      ...this.trajectories.map((t, i) =>
        el(
          'li',
          {},
          el('span', { class: 'swatch', style: `background:${PALETTE[i % PALETTE.length]}` }),
          `semente ${t.seed}: retorno ${fmt.num(t.return)}`,
          t.success === null || t.success === undefined ? '' : t.success ? ' · chegou' : ' · não chegou',
        ),
      ),
    );
    const described = this.trajectories
      .map((t) => `semente ${t.seed}: ${t.states.length - 1} passos, ${t.success ? 'chegou ao objetivo' : 'não chegou'}`)
      .join('; ');
    this.canvas.setAttribute('aria-label', `Trajetórias de ${this.trajectories.length} episódios de avaliação. ${described}.`);
    this.surface.schedule();
  }

  paint(ctx, w, h) {
    const v = fitView(w, h, this.trajectories);
    drawArena(ctx, w, h, v);
    this.trajectories.forEach((t, i) => {
      const color = PALETTE[i % PALETTE.length];
      const start = t.states[0];
      const end = t.states[t.states.length - 1];
      drawObstacles(ctx, v, start.obstacles);
      if (Array.isArray(start.goal)) drawGoal(ctx, v, start.goal, start.goal_radius ?? 0.3, color);
      ctx.save();
      ctx.strokeStyle = color;
      ctx.lineWidth = 2;
      ctx.beginPath();
      for (const s of t.states) ctx.lineTo(v.X(s.x), v.Y(s.y));
      ctx.stroke();
      ctx.lineWidth = 2;
      ctx.fillStyle = '#fff';
      ctx.beginPath();
      ctx.arc(v.X(start.x), v.Y(start.y), 5, 0, 2 * Math.PI);
      ctx.fill();
      ctx.stroke();
      ctx.fillStyle = color;
      ctx.fillRect(v.X(end.x) - 4, v.Y(end.y) - 4, 8, 8);
      ctx.restore();
    });
  }
}
