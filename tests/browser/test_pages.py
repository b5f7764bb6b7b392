"""The service's HTML pages in a real browser (headless Chromium): submit a job from the form
of the process page, watch its progress bar move, see its frame, plots and movie (playable:
readyState >= 2), cancel a second job from its page, a sweep's page with its children and
sheet, and hostile text shown as text. Screenshots go to $SPHDROP_ARTIFACTS."""

import time

import pytest
from selenium.webdriver.common.by import By
from selenium.webdriver.support.ui import Select, WebDriverWait

from sphdrop_client import Client


def wait_for(driver, condition, timeout=60, what="condition"):
    return WebDriverWait(driver, timeout, poll_frequency=0.1).until(lambda d: condition(d), message=what)


def text_of(driver, element_id):
    return driver.find_element(By.ID, element_id).text


def test_submit_watch_and_play(server, browser, shots):
    browser.get(server.url + "/")
    assert "sphdrop" in browser.title
    shots(browser, "01-landing")
    browser.find_element(By.LINK_TEXT, "Processes").click()
    wait_for(browser, lambda d: d.find_elements(By.LINK_TEXT, "sph-drop"), what="process list")
    shots(browser, "02-processes")
    browser.find_element(By.LINK_TEXT, "sph-drop").click()

    # the form: a preset, more steps, a frame every 1000 steps. The run lasts several of the
    # page's 1 s polls even on a fast machine (6000 steps once took 2 s here), so that the
    # progress bar is seen in the middle at least twice.
    wait_for(browser, lambda d: len(Select(d.find_element(By.ID, "preset")).options) > 3, what="presets loaded")
    Select(browser.find_element(By.ID, "preset")).select_by_visible_text("quick-demo")
    wait_for(browser, lambda d: "lattice" in d.find_element(By.ID, "inputs").get_attribute("value"), what="preset shown")
    browser.find_element(By.ID, "steps").send_keys("20000")
    browser.find_element(By.ID, "frame-every").send_keys("1000")
    shots(browser, "03-process-form")
    browser.find_element(By.ID, "submit").click()

    wait_for(browser, lambda d: "/jobs/" in d.current_url, what="job page after submitting")
    job_id = browser.current_url.rstrip("/").split("/")[-1]
    assert browser.find_element(By.TAG_NAME, "body").get_attribute("data-page") == "job"

    # the progress bar moves while the job runs
    seen, shot_mid = [], False
    deadline = time.monotonic() + 180
    while True:
        status = text_of(browser, "status")
        value = int(browser.find_element(By.ID, "progress").get_attribute("value"))
        if status == "successful":
            break
        assert time.monotonic() < deadline, "job did not finish; last progress %s" % seen[-1:]
        assert status in ("accepted", "running"), text_of(browser, "message")
        if not seen or value != seen[-1]:
            seen.append(value)
        if not shot_mid and 20 <= value <= 80:
            shots(browser, "04-job-running")
            shot_mid = True
        time.sleep(0.1)
    middle = [v for v in seen if 0 < v < 100]
    assert len(middle) >= 2 and middle == sorted(middle), seen
    assert browser.find_element(By.ID, "progress").get_attribute("value") == "100"

    # the latest frame, the plots and the movie
    wait_for(browser, lambda d: d.execute_script(
        "const f = document.getElementById('frame'); return f.complete && f.naturalWidth > 0 && !f.hidden;"),
        what="latest frame shown")
    frame_name = browser.find_element(By.ID, "frame").get_attribute("data-name")
    assert frame_name == "frames/frame_00020.png"
    wait_for(browser, lambda d: d.find_elements(By.CSS_SELECTOR, "#energy-plot polyline"), what="energy plot")
    wait_for(browser, lambda d: d.find_elements(By.CSS_SELECTOR, "#shape-plot polyline"), what="shape plot")
    ready = wait_for(browser, lambda d: d.execute_script(
        "const v = document.getElementById('movie');"
        "if (!v.getAttribute('src')) return false;"
        "if (v.readyState < 2) { v.play().catch(() => {}); return false; }"
        "return v.readyState;"), timeout=60, what="movie playable")
    assert ready >= 2
    size = browser.execute_script("const v = document.getElementById('movie'); return [v.videoWidth, v.videoHeight, v.duration];")
    assert size[0] == 800 and size[1] == 800 and size[2] == pytest.approx(2.1, abs=0.15)  # 21 frames at 10 fps
    names = [a.text for a in browser.find_elements(By.CSS_SELECTOR, "#outputs tbody td:first-child a")]
    assert "movie.mp4" in names and "energy.csv" in names
    wait_for(browser, lambda d: d.find_element(By.ID, "cancel").get_attribute("hidden") is not None, what="no cancel when final")
    browser.execute_script("document.getElementById('movie').scrollIntoView()")
    shots(browser, "05-job-finished-movie")
    browser.execute_script("window.scrollTo(0, 0)")
    shots(browser, "06-job-finished-top")

    browser.get(server.url + "/jobs")
    row = wait_for(browser, lambda d: d.find_elements(By.CSS_SELECTOR, "tr[data-job='%s']" % job_id), what="job listed")
    assert "successful" in row[0].text
    shots(browser, "07-job-list")


def test_cancel_a_job_from_its_page(server, browser, shots):
    client = Client(server.url)
    job = client.submit({"initial": {"lattice": [20, 20]}, "time": {"steps": 5_000_000},
                         "output": {"frame_every": 2000, "frame": {"width": 300, "height": 300}}})
    browser.get(server.url + "/jobs/" + job.id)
    wait_for(browser, lambda d: text_of(d, "status") == "running", what="second job running")
    wait_for(browser, lambda d: not text_of(d, "f-step").startswith("0 of") and text_of(d, "f-step"),
             timeout=60, what="second job stepping")
    shots(browser, "08-second-job-running")
    browser.find_element(By.ID, "cancel").click()
    wait_for(browser, lambda d: text_of(d, "status") == "dismissed", timeout=30, what="dismissed after cancel")
    assert "cancelled by the client" in text_of(browser, "message")
    assert job.refresh()["status"] == "dismissed"
    wait_for(browser, lambda d: d.find_element(By.ID, "cancel").get_attribute("hidden") is not None)
    shots(browser, "09-second-job-cancelled")


def test_sweep_page_and_hostile_text(server, browser, shots):
    client = Client(server.url)
    hostile = '<img src=x onerror="document.title=\'pwned\'"><script>document.title="pwned"</script>'
    sweep = client.sweep({"initial": {"lattice": [12, 12]}, "time": {"steps": 600},
                          "output": {"frame_every": 100, "snapshot_every": 300, "frame": {"width": 200, "height": 200}}},
                         vary={"kernel.adke.k": [0.8, 1.0]}, tags={"note": hostile})
    browser.get(server.url + "/jobs/" + sweep.id)
    assert browser.find_element(By.TAG_NAME, "body").get_attribute("data-page") == "sweep"
    wait_for(browser, lambda d: text_of(d, "status") == "successful", timeout=180, what="sweep successful")
    wait_for(browser, lambda d: d.execute_script(
        "const s = document.getElementById('sheet'); return s.complete && s.naturalWidth > 0 && !s.hidden;"),
        what="sheet shown")
    rows = browser.find_elements(By.CSS_SELECTOR, "#children tbody tr")
    assert len(rows) == 2 and all("successful" in r.text for r in rows)
    assert "kernel.adke.k=0.8" in rows[0].text
    # the hostile tag is text on the page, not markup: no injected element ran or exists
    assert hostile in text_of(browser, "f-tags")
    assert browser.title != "pwned"
    assert not browser.find_elements(By.CSS_SELECTOR, "img[src='x']")
    assert not browser.find_elements(By.XPATH, "//main//script")
    shots(browser, "10-sweep")
    browser.get(server.url + "/jobs")
    wait_for(browser, lambda d: d.find_elements(By.CSS_SELECTOR, "tr[data-job='%s']" % sweep.id))
    assert browser.title != "pwned" and not browser.find_elements(By.CSS_SELECTOR, "img[src='x']")
    assert hostile in browser.find_element(By.CSS_SELECTOR, "tr[data-job='%s']" % sweep.id).text
