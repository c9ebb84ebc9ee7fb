// The course index's progress: for the signed-in student, each lesson read to the end or not and,
// for each piece of it that records work (a playground, an experiment, an evaluation, a
// comparison), whether it was done there — as the server computes it.

import { api, me } from './api.js';
import { lessonMarks } from './checklist-view.js';
import { el, errorContent, signInLink } from './ui.js';

const summary = document.getElementById('course-progress');

async function show() {
  const items = document.querySelectorAll('.lesson-item[data-slug]');
  let progress;
  try {
    if (!(await me())) {
      summary.replaceChildren(el('p', {}, 'Para acompanhar o seu progresso e guardar os seus treinos, ', signInLink('entre na sua turma'), '.'));
      return;
    }
    progress = await api('/api/progress');
  } catch (error) {
    summary.replaceChildren(el('p', { class: 'form-error', role: 'alert' }, ...errorContent(error)));
    return;
  }
  const bySlug = new Map(progress.lessons.map((l) => [l.slug, l]));
  for (const item of items) {
    const p = bySlug.get(item.dataset.slug);
    if (!p) continue;
    item.dataset.done = String(p.done);
    item.querySelector('.lesson-link').after(el('span', { class: `lesson-status${p.done ? ' done' : ''}`, text: lessonMarks(p) }));
  }
  summary.replaceChildren(
    el('p', {}, `${progress.name}: ${progress.done} de ${progress.total} lições concluídas. `, el('a', { href: '/progresso', text: 'Ver o checklist e o certificado' })),
    el('progress', { max: progress.total, value: progress.done, 'aria-label': 'Lições concluídas' }),
  );
}

show();
