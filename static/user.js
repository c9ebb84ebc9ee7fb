// The header's account slot, on every page: who is signed in and their class (the owner of their
// jobs, grades and certificate), or the way in; and, in a lesson, the visit the course index
// counts (only for a signed-in student: the server keeps nothing of anyone else).

import { api, ApiError, me, signOut } from './api.js';
import { el, signInLink } from './ui.js';

const onJoinPage = window.location.pathname === '/entrar';
// The instructor's page has its own sign-in: a student's one in the header would only confuse.
const quiet = onJoinPage || window.location.pathname === '/instrutor';

function show(slot, who) {
  if (!who) {
    // /entrar is the form itself: a link to it there would lead nowhere.
    slot.replaceChildren(quiet ? '' : signInLink());
    return;
  }
  const button = el('button', { type: 'button', class: 'user-signout', text: 'Sair' });
  button.addEventListener('click', async () => {
    button.disabled = true;
    try {
      await signOut();
    } catch (error) {
      button.disabled = false;
      window.alert(`Não foi possível sair: ${error.message}`);
      return;
    }
    // Every widget of the page was built for this student: start over as nobody.
    if (!onJoinPage) window.location.reload();
  });
  slot.replaceChildren(
    el('span', { class: 'user-name' }, `Olá, ${who.student.display_name}`, el('span', { class: 'user-class', text: ` · ${who.class.name}` })),
    el('a', { href: '/entrar', class: 'user-account', text: 'conta' }),
    button,
  );
}

const lesson = document.querySelector('article.lesson[data-slug]');

/** Tells the server the student opened this lesson, or with `read` reached its end (the index's progress). */
async function recordVisit(read = false) {
  if (!lesson) return;
  try {
    if (!(await me())) return;
    await api('/api/progress/visits', { method: 'POST', body: { slug: lesson.dataset.slug, read } });
  } catch (error) {
    if (!(error instanceof ApiError)) throw error;
    console.warn('progresso não registrado:', error.message);
  }
}

/** A lesson counts as read once its last lines have been on screen, not on opening it. */
function watchTheEnd() {
  if (!lesson) return;
  const end = document.querySelector('.lesson-nav') ?? lesson.lastElementChild;
  if (!end) return;
  const seen = new IntersectionObserver((entries) => {
    if (!entries.some((e) => e.isIntersecting)) return;
    seen.disconnect();
    lesson.dataset.read = 'true';
    recordVisit(true);
  });
  seen.observe(end);
}

const slot = document.getElementById('user-slot');
if (slot) {
  me()
    .then((who) => show(slot, who))
    .catch(() => show(slot, null));
  window.addEventListener('reforco:me', (e) => show(slot, e.detail));
}
recordVisit();
watchTheEnd();

// A button that prints the page (the certificate's): the Content-Security-Policy refuses inline
// handlers.
for (const button of document.querySelectorAll('[data-print]')) button.addEventListener('click', () => window.print());
