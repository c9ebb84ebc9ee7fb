// What an env's numbers mean, as the server describes them: the `layout` of GET /api/envs/{id},
// written once beside each env (src/rl/env/). Its observation's groups and components (symbol,
// label, unit, bounds), its actions (the robot's `v = 0,5·a0 m/s` included), the seconds of
// simulated time per step, how to draw it, and the limits its texts quote. No page keeps a copy.

import { fmt } from './ui.js';

/** How the pages draw the env: 'cartpole', 'robot' or 'none'. */
export const viewOf = (env) => env?.layout?.view ?? 'none';

/** Seconds of simulated time per step: an episode plays at this pace in real time. */
export const stepSeconds = (env) => env.layout.dt;

/** The limit `name` (`x_threshold`, `max_linear`…) of the env: `{name, value, unit, label}`. */
export const limitOf = (env, name) => env.layout.limits.find((l) => l.name === name);

/** A number as the lessons write it: `x` to at most `decimals` decimals, float noise read as 0. */
const formats = new Map();
export function dec(x, decimals = 4) {
  if (!Number.isFinite(x)) return '—';
  if (!formats.has(decimals)) formats.set(decimals, new Intl.NumberFormat('pt-BR', { maximumFractionDigits: decimals }));
  const r = Number(x.toFixed(decimals));
  return formats.get(decimals).format(Object.is(r, -0) ? 0 : r);
}

/** A bound as the student should read it (`null`: unbounded). */
export function bound(x, sign) {
  if (x === null || x === undefined || !Number.isFinite(x)) return sign < 0 ? '−∞' : '+∞';
  return fmt.num(x, 4);
}

const clip = (x, low, high) => Math.max(low ?? -Infinity, Math.min(high ?? Infinity, x));

/** The action applied, in words: `1 (empurrar o carrinho para a direita (10 N))`, `[1; 0] → v = 0,5 m/s, ω = 0 rad/s`. */
export function describeAction(action, env) {
  if (action === null || action === undefined) return '—';
  const layout = env.layout.action;
  if (layout.type === 'Discrete') {
    const label = layout.choices[action];
    return label ? `${action} (${label})` : String(action);
  }
  const list = `[${action.map((a) => dec(a, 2)).join('; ')}]`;
  const applied = layout.components
    .filter((c) => c.applied)
    .map((c) => `${c.applied.symbol} = ${dec(c.applied.scale * clip(action[c.index], c.low, c.high), 3)} ${c.applied.unit}`);
  return applied.length ? `${list} → ${applied.join(', ')}` : list;
}

/** The action, short, for a table: `1 →`, `[0,3; 1]`. */
export function shortAction(action, env) {
  if (action === null || action === undefined) return 'reset';
  if (typeof action === 'number') {
    const choices = env.layout.action.choices ?? [];
    // Two choices read as a push to each side.
    return choices.length === 2 ? `${action} ${action === 0 ? '←' : '→'}` : String(action);
  }
  return `[${action.map((a) => dec(a, 2)).join('; ')}]`;
}

/** What a Box action component does: `a0 = 0,5 → v = 0,25 m/s`. */
export function appliedText(component, value) {
  const a = component.applied;
  const head = `${component.symbol} = ${fmt.num(value, 2)}`;
  return a ? `${head} → ${a.symbol} = ${fmt.num(a.scale * value, 2)} ${a.unit}` : head;
}

/** The sentence of a Box action component for a list: `v = 0,5·a0 m/s (negativa: ré)`. */
export function appliedRule(component) {
  const a = component.applied;
  if (!a) return component.label;
  return `${component.label}: ${a.symbol} = ${dec(a.scale, 3)}·${component.symbol} ${a.unit} (${a.sign})`;
}

/** For a robot's render state: the goal's distance (m) and bearing from the heading (rad). */
export function goalFromState(s) {
  if (!s || !Array.isArray(s.goal)) return null;
  const d = Math.hypot(s.goal[0] - s.x, s.goal[1] - s.y);
  let e = Math.atan2(s.goal[1] - s.y, s.goal[0] - s.x) - s.theta;
  e = Math.atan2(Math.sin(e), Math.cos(e));
  return { d, e };
}
