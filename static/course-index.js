// The course index's progress: for the student named in the header, each lesson read to the end
// or not and, for each piece of it that records work (a playground, an experiment, an evaluation,
// a comparison), whether it was done there — as the server computes it.

import { api, currentUser } from './api.js';
import { el } from './ui.js';

const summary = document.getElementById('course-progress');

async function show() {
  const items = document.querySelectorAll('.lesson-item[data-slug]');
  for (const item of items) item.querySelector('.lesson-status')?.remove();
  if (!currentUser()) {
    summary.replaceChildren(el('p', { text: 'Escolha um nome no topo da página para acompanhar seu progresso.' }));
    return;
  }
  let progress;
  try {
    progress = await api('/api/progress');
  } catch (error) {
    summary.replaceChildren(el('p', { class: 'form-error', role: 'alert', text: error.message }));
    return;
  }
  const bySlug = new Map(progress.lessons.map((l) => [l.slug, l]));
  for (const item of items) {
    const p = bySlug.get(item.dataset.slug);
    if (!p) continue;
    const marks = [p.read ? '✓ lida até o fim' : p.opened ? 'aberta, ainda não lida até o fim' : 'não aberta'];
    const done = p.activities.filter((a) => a.done).length;
    if (p.activities.length) {
      const missing = new Map();
      for (const a of p.activities.filter((x) => !x.done)) missing.set(a.asks, (missing.get(a.asks) ?? 0) + 1);
      const list = [...missing].map(([asks, n]) => (n > 1 ? `${n} × ${asks}` : asks)).join('; ');
      marks.push(
        done === p.activities.length
          ? `✓ ${done} de ${p.activities.length} atividades feitas`
          : `${done} de ${p.activities.length} atividades feitas (falta: ${list})`,
      );
    }
    item.dataset.done = String(p.done);
    item.querySelector('.lesson-link').after(el('span', { class: `lesson-status${p.done ? ' done' : ''}`, text: marks.join(' · ') }));
  }
  summary.replaceChildren(
    el('p', { text: `${progress.owner}: ${progress.done} de ${progress.total} lições concluídas.` }),
    el('progress', { max: progress.total, value: progress.done, 'aria-label': 'Lições concluídas' }),
  );
}

show();
window.addEventListener('reforco:user', show);
