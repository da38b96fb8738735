"""tests/browser.py - a report page opened in headless Chromium, driven by selenium.

    /usr/bin/python3 tests/browser.py PAGE SHOT.png PROFILE_DIR

Run by tests/harness.py's browser_check with Debian's python3 (which has
the package python3-selenium).  Opens PAGE from disk, writes a screenshot of
the whole page to SHOT.png, and prints one JSON object of what it found:

    images   [[src, naturalWidth], ...] of every picture
    missing  the '#' links of the page that name no element
    labels   the text of every figure's label
    flip     the label of the first flipping figure before a press of its
             button, after one, after a second (and the picture shown)
    crop     the screenshot (PNG, base64) of the first crop of the
             differences, as the browser draws it
"""
import base64
import json
import sys

from selenium import webdriver
from selenium.webdriver.chrome.options import Options
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By


def main():
    page, shot, profile = sys.argv[1:4]
    opts = Options()
    for flag in ('--headless=new', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
                 '--disable-background-networking', '--disable-component-update', '--disable-sync',
                 '--disable-dev-shm-usage', '--user-data-dir=' + profile, '--window-size=1400,1000'):
        opts.add_argument(flag)
    opts.binary_location = '/usr/bin/chromium'
    d = webdriver.Chrome(service=Service('/usr/bin/chromedriver'), options=opts)
    try:
        d.get('file://' + page)
        d.execute_script('return document.readyState')
        out = {'images': d.execute_script(
            'return Array.from(document.images).map(function (i) {'
            ' return [i.getAttribute("src"), i.complete ? i.naturalWidth : 0]; });'),
            'missing': d.execute_script(
            'return Array.from(document.querySelectorAll("a[href^=\'#\']")).map(function (a) {'
            ' return a.getAttribute("href"); }).filter(function (h) {'
            ' return !document.getElementById(h.slice(1)); });'),
            'labels': [l.text for l in d.find_elements(By.CSS_SELECTOR, 'figcaption .label')],
            'flip': [], 'crop': ''}
        buttons = d.find_elements(By.CSS_SELECTOR, 'button.flip')
        if buttons:
            fig = buttons[0].find_element(By.XPATH, './ancestor::figure')

            def state():
                """The label and the picture shown of the flipping figure."""
                shown = [i.get_attribute('alt') for i in fig.find_elements(By.TAG_NAME, 'img')
                         if i.is_displayed()]
                return [fig.find_element(By.CSS_SELECTOR, '.label').text, shown]
            out['flip'].append(state())
            for _ in range(2):
                d.execute_script('arguments[0].scrollIntoView();', buttons[0])
                buttons[0].click()
                out['flip'].append(state())
        crops = [i for i in d.find_elements(By.CSS_SELECTOR, 'figure.crop img')
                 if (i.get_attribute('alt') or '').startswith('differences')]
        if crops:
            d.execute_script('arguments[0].scrollIntoView();', crops[0])
            out['crop'] = base64.b64encode(crops[0].screenshot_as_png).decode()
        height = d.execute_script('return document.documentElement.scrollHeight')
        d.set_window_size(1400, min(max(height, 600), 12000))
        d.execute_script('window.scrollTo(0, 0);')
        d.save_screenshot(shot)
        print(json.dumps(out))
    finally:
        d.quit()


if __name__ == '__main__':
    main()
