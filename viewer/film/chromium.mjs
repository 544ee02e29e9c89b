// The flags every headless run of Debian's Chromium gets (the film renderer and the browser
// test): no sandbox (CI runs as root), no GPU (WebGL2 on SwiftShader), nothing fetched.
export const CHROMIUM_ARGS = [
  "--headless",
  "--no-sandbox",
  "--disable-gpu",
  "--disable-quic",
  "--no-first-run",
  "--disable-background-networking",
  "--disable-component-update",
  "--disable-sync",
  "--enable-unsafe-swiftshader",
];
