// The course index's progress: for the student named in the header, each lesson read or not and,
// for lessons that train, whether one of their jobs there has finished — as the server computes it.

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
    const marks = [p.read ? '✓ lida' : 'não lida'];
    if (p.practice_envs.length) marks.push(p.practiced ? `✓ treino concluído (${p.practice_envs.join(', ')})` : `falta um treino concluído em ${p.practice_envs.join(' ou ')}`);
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
