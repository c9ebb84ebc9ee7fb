// Mounts the widgets a lesson places: each `[data-widget]` placeholder gets the module named by
// its kind, `static/<kind>.js`, whose `mount(node)` builds it (src/course/widget.rs holds the
// kinds; this file keeps no list of them).

import { needsSignIn } from './api.js';
import { el, errorContent } from './ui.js';

const KIND = /^[a-z0-9-]+$/;

for (const node of document.querySelectorAll('[data-widget]')) {
  const kind = node.dataset.widget;
  const fail = (message) => {
    node.dataset.mounted = 'failed';
    window.__reforcoErrors?.push(`widget ${kind}: ${message}`);
    node.replaceChildren(el('p', { class: 'form-error', role: 'alert', text: message }));
  };
  if (!KIND.test(kind)) {
    fail(`Este tipo de widget (“${kind}”) não existe nesta versão do Reforço.`);
    continue;
  }
  import(`./${kind}.js`)
    .then((module) => module.mount(node))
    .then(() => {
      node.dataset.mounted = 'true';
    })
    .catch((error) => {
      // Signed out is not a failure of the page: the widget says how to sign in.
      if (needsSignIn(error)) {
        node.dataset.mounted = 'signed-out';
        node.replaceChildren(el('p', { class: 'form-error', role: 'alert' }, ...errorContent(error)));
        return;
      }
      console.error(error);
      fail(`O widget não pôde ser montado: ${error.message}`);
    });
}
