// browser.mjs: a view.html in a real browser (tests/test_viewer runs it; node test/browser.mjs PAGE [SHOTS_DIR]).
// Debian's chromium, headless, drawing WebGL with SwiftShader, opens PAGE from file:// and the test checks:
//   1. the page is ready and its canvas is not blank (more than 5 % of its pixels differ from its
//      commonest colour, in more than 20 colours: bodies, not a cleared screen);
//   2. moving the time slider (an input event on the range element, as a user's drag makes) changes the
//      drawn frame: two screenshots of the canvas differ, and the slider's frame is the one shown;
//   3. the console shows no error and the page threw nothing;
//   4. no request leaves the machine: every request the page makes is file:, data: or blob: (the page
//      should make none beyond itself), and the browser's own background services are off.
// With --sweep or --plan, PAGE is a page that chooses between runs (a sweep's view.html, src/sweep/sweep_view.c;
// a plan's, src/app/view_plan.c): its list shows the first run's own page in its frame, drawn; choosing the
// second loads that one's page, drawn, and the drawn frame changes (the two canvases differ); and 3, 4 as above.
// A run's page counts as drawn once its player is ready and its canvas has more than 20 colours, within 60 s
// of the page's load (SwiftShader draws slowly on a loaded machine); when it is not, the check says what
// the frame held (ready or not, the canvas's size and colours, a lost WebGL context, the page's error).
// Each check prints one line "ok N - what" or "not ok N - what: why" (TAP), and the exit status is the
// number of failed checks.
import { chromium } from 'playwright-core';
import { writeFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

const select = ['--sweep', '--plan'].includes(process.argv[2]);
const page_path = process.argv[select ? 3 : 2];
const shots = select ? null : process.argv[3];
if (!page_path) { console.error('usage: node test/browser.mjs PAGE.html [SHOTS_DIR] | --sweep|--plan VIEW.html'); process.exit(2); }
const url = pathToFileURL(resolve(page_path)).href;
const executablePath = process.env.CHROMIUM || '/usr/bin/chromium';

// the flags this machine needs (as root: --no-sandbox; a closed network: no background services).
// Not --disable-gpu-sandbox: with it, chromium 156 draws no WebGL here (a blank canvas).
const args = ['--headless=new', '--use-gl=swiftshader', '--enable-unsafe-swiftshader', '--no-sandbox',
  '--disable-quic', '--no-first-run', '--disable-background-networking',
  '--disable-component-update', '--disable-sync', '--disable-default-apps', '--disable-extensions',
  '--metrics-recording-only', '--no-default-browser-check', '--disable-domain-reliability'];

let failed = 0, n = 0;
class Done extends Error {}

// The run's page in the frame, once drawn: { drawn: true, image } (its canvas as a data URL), or
// { drawn: false, why } after 60 s.
async function frameDrawn(page, suffix) {
  const deadline = Date.now() + 60000;
  let last = 'no frame shows it';
  for (;;) {
    const f = page.frames().find((fr) => fr.url().endsWith(suffix));
    if (f) {
      const s = await f.evaluate(() => {
        const v = window.handsimView, c = document.querySelector('#scene canvas');
        const e = document.getElementById('error');
        const r = { ready: !!(v && v.ready), error: e ? e.textContent : '' };
        if (!c) return r;
        r.size = `${c.width}x${c.height}`;
        const gl = c.getContext('webgl2');
        r.lost = !!(gl && gl.isContextLost());
        if (!r.ready || !c.width || !c.height) return r;
        const g = Object.assign(document.createElement('canvas'), { width: c.width, height: c.height }).getContext('2d');
        g.drawImage(c, 0, 0);
        const px = g.getImageData(0, 0, c.width, c.height).data, seen = new Set();
        for (let i = 0; i < px.length; i += 400) seen.add(px[i] * 65536 + px[i + 1] * 256 + px[i + 2]);
        r.colours = seen.size;
        if (r.colours > 20) r.image = c.toDataURL();
        return r;
      }).catch((e) => ({ evaluate: String(e).split('\n')[0] }));
      if (s.image) return { drawn: true, image: s.image };
      last = JSON.stringify(s);
    }
    if (Date.now() > deadline) return { drawn: false, why: `after 60 s: ${last}` };
    await page.waitForTimeout(100);
  }
}

async function selectChecks(page) {
  const options = await page.evaluate(() => [...document.querySelectorAll('#variant option')].map((o) => o.value));
  check(options.length >= 2, 'the page lists its runs', `${options.length} runs listed`);
  if (options.length < 2) return;
  const first = await frameDrawn(page, options[0]);
  check(first.drawn, 'the first run is drawn in the frame', `${options[0]}: ${first.why}`);
  await page.selectOption('#variant', options[1]);
  const second = await frameDrawn(page, options[1]);
  check(second.drawn, 'choosing another run shows it, drawn', `${options[1]}: ${second.why}`);
  check(first.drawn && second.drawn && first.image !== second.image, 'choosing another run changes the drawn frame',
    first.drawn && second.drawn ? 'the two canvases are the same' : 'not both drawn');
}
function check(ok, what, why) {
  n++;
  if (ok) console.log(`ok ${n} - ${what}`);
  else { failed++; console.log(`not ok ${n} - ${what}: ${why}`); }
}

// playwright starts the browser with a fresh profile folder of its own (--user-data-dir), removed at close
const browser = await chromium.launch({ executablePath, args });
const context = await browser.newContext({ viewport: { width: 960, height: 720 }, offline: true });
try {
  const page = await context.newPage();
  const errors = [], requests = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(`console: ${m.text()}`); });
  page.on('pageerror', (e) => errors.push(`page error: ${e.message}`));
  context.on('request', (r) => requests.push(r.url()));
  await page.goto(url, { waitUntil: 'load' });
  if (select) {
    await selectChecks(page);
    check(errors.length === 0, 'no console error and no uncaught exception', errors.join(' | '));
    const outside = requests.filter((u) => !/^(file|data|blob):/.test(u));
    check(outside.length === 0, 'no request leaves the machine', `requests: ${outside.join(', ')}`);
    throw new Done();
  }
  await page.waitForFunction(() => window.handsimView && window.handsimView.ready, null, { timeout: 30000 });
  const count = await page.evaluate(() => window.handsimView.frameCount());

  // 1. not blank: the WebGL canvas read back through a 2D canvas
  const stats = async () => page.evaluate(() => {
    const c = document.querySelector('#scene canvas');
    const g = Object.assign(document.createElement('canvas'), { width: c.width, height: c.height }).getContext('2d');
    g.drawImage(c, 0, 0);
    const px = g.getImageData(0, 0, c.width, c.height).data, count = new Map();
    for (let i = 0; i < px.length; i += 4) {
      const k = (px[i] >> 3) * 1024 + (px[i + 1] >> 3) * 32 + (px[i + 2] >> 3);
      count.set(k, (count.get(k) || 0) + 1);
    }
    const top = Math.max(...count.values());
    return { drawn: 1 - top / (px.length / 4), colours: count.size, w: c.width, h: c.height };
  });
  // a cleared canvas (or one WebGL never drew) has one colour; the hand, the object and the table many.
  // Waited for (up to 10 s) rather than read once: under load the first frame can come after `ready`
  // (it did once in make test, 0 % drawn; alone the same page passed three times in three)
  const drawn = (s) => s.drawn > 0.05 && s.colours > 20;
  let s0 = await stats();
  for (let t = 0; t < 100 && !drawn(s0); t++) {
    await page.waitForTimeout(100);
    s0 = await stats();
  }
  check(drawn(s0), 'the canvas is drawn (not blank)',
    `${(100 * s0.drawn).toFixed(1)} % of ${s0.w}x${s0.h} pixels differ from the commonest colour, ${s0.colours} colours`);

  // 2. the slider moves the frame
  const canvas = page.locator('#scene canvas');
  const before = await canvas.screenshot();
  const last = count - 1;
  await page.evaluate((i) => {
    const s = document.getElementById('slider');
    s.value = String(i);
    s.dispatchEvent(new Event('input', { bubbles: true }));
  }, last);
  const shown = await page.evaluate(() => window.handsimView.frame());
  const after = await canvas.screenshot();
  const differ = Buffer.compare(before, after) !== 0;
  check(count > 1 && shown === last && differ, 'moving the slider changes the drawn frame',
    `${count} frames; the slider set frame ${last}, the page shows ${shown}; screenshots ${differ ? 'differ' : 'are the same'}`);
  if (shots) { writeFileSync(join(shots, 'first.png'), before); writeFileSync(join(shots, 'last.png'), after); }

  // play a little: the clock moves the frame on its own
  // play: the clock moves the frames on its own (within 10 s: SwiftShader draws slowly on a loaded machine)
  await page.evaluate(() => { window.handsimView.setFrame(0); document.getElementById('play').click(); });
  const played = await page.waitForFunction(() => window.handsimView.frame() > 0, null, { timeout: 10000 })
    .then(() => true, () => false);
  check(played, 'play advances the frames', 'after 10 s of play the page still shows frame 0');

  // 3. no console error
  check(errors.length === 0, 'no console error and no uncaught exception', errors.join(' | '));

  // 4. nothing leaves the machine
  const outside = requests.filter((u) => !/^(file|data|blob):/.test(u));
  check(outside.length === 0, 'no request leaves the machine', `requests: ${outside.join(', ')}`);
  check(requests.length <= 1, 'the page loads nothing beyond itself', `requests: ${requests.join(', ')}`);
} catch (e) {
  if (!(e instanceof Done)) throw e;
} finally {
  await browser.close();
}
console.log(`1..${n}`);
process.exit(failed);
