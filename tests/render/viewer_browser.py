#!/usr/bin/python3
"""The viewer page in a real browser (CTest: viewer_browser).

Writes `normpack view` pages of a mesh and opens them in headless Chromium
(Debian chromium, chromium-driver, python3-selenium; images compared with
python3-pil): the page must log no console error and reach "ready", and a
screenshot of its canvas in each shading mode must match `normpack render
--panel` of the same camera, which draws with the same programs through EGL
on llvmpipe, within the tolerance below. Then it corrupts one constant of
the page's GLSL ES decoder and checks that the comparison fails: the test
would catch a broken shader decode.

Exit 0 pass, 1 fail, 77 skip (CTest's SKIP_RETURN_CODE) naming what is
missing.

  viewer_browser.py NORMPACK MESH WORK_DIR
"""
import io
import os
import re
import shutil
import subprocess
import sys

SKIP = 77
SIZE = 384
CODEC = "dense-barycentric:covering-34:12"
# The tolerance. The two renderers (llvmpipe; Chromium's ANGLE on
# SwiftShader) rasterise and round differently: a pixel on a triangle's edge
# or on a sharp edge of the environment's reflection can go either way. So
# at most 0.5% of the pixels may differ by more than 24 (of 255) in a channel,
# and the mean difference over every channel of every pixel must stay under
# 0.5 (measured on Debian 12's Chromium and Mesa: 0.04% and 0.07 in each
# mode). The corrupted decoder moves 22% of the pixels, by 15 on average.
MAX_FAR_FRACTION = 0.005
FAR = 24
MAX_MEAN = 0.5


def skip(why):
    print("SKIP: " + why)
    sys.exit(SKIP)


def main():
    if len(sys.argv) != 4:
        print(__doc__)
        return 2
    normpack, mesh, work = sys.argv[1:]
    os.makedirs(work, exist_ok=True)
    try:
        from PIL import Image, ImageChops  # noqa: F401
    except ImportError:
        skip("no PIL for Python (Debian python3-pil)")
    try:
        from selenium import webdriver
        from selenium.webdriver.common.action_chains import ActionChains
        from selenium.webdriver.chrome.service import Service
        from selenium.webdriver.common.by import By
        from selenium.webdriver.support.ui import WebDriverWait
    except ImportError:
        skip("no selenium for Python (Debian python3-selenium)")
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    driver_path = shutil.which("chromedriver")
    if not chromium:
        skip("no chromium on PATH (Debian chromium)")
    if not driver_path:
        skip("no chromedriver on PATH (Debian chromium-driver)")

    def run(args):
        return subprocess.run([normpack] + args, capture_output=True, text=True)

    refs = {}
    for mode in ("original", "decoded", "difference"):
        out = os.path.join(work, "render-%s.png" % mode)
        r = run(["render", mesh, "--codec", CODEC, "--panel", mode, "--size", str(SIZE), "-o", out])
        if r.returncode == 3 and "EGL" in r.stderr:
            skip("the offline render has no EGL: " + r.stderr.strip())
        if r.returncode != 0:
            print("normpack render failed (%d): %s" % (r.returncode, r.stderr))
            return 1
        refs[mode] = Image.open(out).convert("RGB")
    page = os.path.join(work, "view.html")
    r = run(["view", mesh, "--codec", CODEC, "-o", page])
    if r.returncode != 0:
        print("normpack view failed (%d): %s" % (r.returncode, r.stderr))
        return 1
    html = open(page, encoding="utf-8").read()
    for forbidden in ("http://", "https://", " src="):
        if forbidden in html:
            print("the page is not self-contained: it holds %r" % forbidden)
            return 1
    # The corruption: the lattice's divisions, one more than the codec's.
    broken_html, n = re.subn(r"#define NP_DENSE_D (\d+)", lambda m: "#define NP_DENSE_D %d" % (int(m.group(1)) + 1), html)
    if n != 1:
        print("found no NP_DENSE_D constant to corrupt in the page's decoder")
        return 1
    broken = os.path.join(work, "view-broken.html")
    open(broken, "w", encoding="utf-8").write(broken_html)

    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    # What a container without a GPU or a user namespace needs: no sandbox,
    # and WebGL through ANGLE on SwiftShader, Chromium's CPU renderer.
    for a in ("--headless=new", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
              "--window-size=%d,%d" % (SIZE + 200, SIZE + 300), "--force-device-scale-factor=1",
              "--disable-extensions", "--no-first-run"):
        options.add_argument(a)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    try:
        driver = webdriver.Chrome(service=Service(driver_path), options=options)
    except Exception as e:  # noqa: BLE001 - whatever keeps the browser from starting
        skip("headless Chromium did not start: %s" % str(e).splitlines()[0])

    def shot(path, mode):
        # A new fragment alone would not reload the page.
        driver.get("about:blank")
        driver.get("file://%s#mode=%s&size=%d" % (os.path.abspath(path), mode, SIZE))
        WebDriverWait(driver, 60).until(lambda d: d.execute_script("return window.normpackStatus"))
        status = driver.execute_script("return window.normpackStatus")
        errors = [e for e in driver.get_log("browser") if e["level"] in ("SEVERE", "ERROR")]
        canvas = driver.find_element(By.ID, "view")
        image = Image.open(io.BytesIO(canvas.screenshot_as_png)).convert("RGB")
        return status, errors, image

    def compare(a, b):
        if a.size != b.size:
            return 1.0, 255.0
        diff = ImageChops.difference(a, b)
        channels = diff.split()
        far = ImageChops.lighter(ImageChops.lighter(channels[0], channels[1]), channels[2])
        hist = far.histogram()
        far_fraction = sum(hist[FAR + 1:]) / float(a.size[0] * a.size[1])
        mean = sum(sum(i * c for i, c in enumerate(ch.histogram())) for ch in channels) / (3.0 * a.size[0] * a.size[1])
        return far_fraction, mean

    failed = False
    try:
        for mode, ref in refs.items():
            status, errors, image = shot(page, mode)
            image.save(os.path.join(work, "browser-%s.png" % mode))
            far, mean = compare(image, ref)
            ok = status == "ready" and not errors and far <= MAX_FAR_FRACTION and mean <= MAX_MEAN
            print("%-10s status %s, %d console errors, %.3f%% of pixels off by more than %d, mean difference %.3f: %s"
                  % (mode, status, len(errors), 100 * far, FAR, mean, "ok" if ok else "FAIL"))
            for e in errors:
                print("  console: " + e["message"])
            failed |= not ok
        # Orbit: a drag across the canvas turns the mesh.
        status, errors, before = shot(page, "decoded")
        canvas = driver.find_element(By.ID, "view")
        ActionChains(driver).move_to_element(canvas).click_and_hold().move_by_offset(80, 0).release().perform()
        after = Image.open(io.BytesIO(canvas.screenshot_as_png)).convert("RGB")
        far, _ = compare(before, after)
        turned = far > 0.05 and driver.execute_script("return window.normpackStatus") == "ready"
        print("orbit: a drag of 80 pixels changes %.1f%% of the pixels: %s" % (100 * far, "ok" if turned else "FAIL"))
        failed |= not turned
        for mode in ("decoded", "difference"):
            status, errors, image = shot(broken, mode)
            image.save(os.path.join(work, "browser-broken-%s.png" % mode))
            far, mean = compare(image, refs[mode])
            caught = status != "ready" or bool(errors) or far > MAX_FAR_FRACTION or mean > MAX_MEAN
            print("broken decoder, %-10s status %s, %.3f%% of pixels off, mean %.3f: %s"
                  % (mode, status, 100 * far, mean, "caught" if caught else "NOT CAUGHT"))
            failed |= not caught
    finally:
        driver.quit()
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
