// Counting what a WebSocket client of `shoal view` receives: used by the browser test
// (view.test.mjs) and the crowd benchmark (viewer/bench/crowd-page.mjs).

/** Counts for `seconds` what a WebSocket client of the server at `url` receives, from the
 * first frame on, after sending `commands`. The client runs in a page of `context` (a
 * Playwright browser context) on the server's own origin (so that the server accepts it, and
 * Chromium lets it reach a local address) whose viewer script is kept from running, so that
 * only the counting client is connected. Gives up `wait` seconds past `seconds` without a
 * frame. */
export async function countStream(context, url, seconds, commands = [], wait = 60) {
  const page = await context.newPage();
  await page.route(/\.js(\?.*)?$/, (r) => r.abort());
  await page.goto(url);
  const m = await page.evaluate(
    async ([seconds, commands, wait]) => {
      const ws = new WebSocket(`ws://${location.host}/ws`, ["shoal.v1"]);
      ws.binaryType = "arraybuffer";
      const r = { bytes: 0, frameBytes: 0, frames: 0, status: null };
      let t0 = 0;
      await new Promise((ok) => {
        ws.onopen = () => commands.forEach((c) => ws.send(JSON.stringify(c)));
        ws.onmessage = (e) => {
          if (typeof e.data === "string") return;
          const b = new Uint8Array(e.data);
          if (b[0] === 2 && t0 === 0) t0 = performance.now();
          if (t0 === 0) return;
          r.bytes += b.length;
          if (b[0] === 2) {
            r.frames++;
            r.frameBytes += b.length;
          } else if (b[0] === 3) r.status = JSON.parse(new TextDecoder().decode(b.subarray(1)));
          if (performance.now() - t0 >= seconds * 1000) ok();
        };
        // No frame at all: give up (the callers' assertions say so).
        setTimeout(ok, (seconds + wait) * 1000);
      });
      r.seconds = t0 ? (performance.now() - t0) / 1000 : 0;
      ws.close();
      return r;
    },
    [seconds, commands, wait],
  );
  await page.close();
  return { ...m, bytesPerSecond: m.bytes / m.seconds, framesPerSecond: m.frames / m.seconds, bytesPerFrame: m.frameBytes / m.frames };
}
