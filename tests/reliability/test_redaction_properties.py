"""Property tests: over generated key, URL and error-text shapes, the secret never survives
:func:`openfmnav.redact.redact_text` / :func:`redact` (and ``api_key_env`` refuses keys)."""

from __future__ import annotations

import os
import string

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from openfmnav.redact import MASK, is_env_var_name, redact, redact_text, redact_url

pytestmark = pytest.mark.reliability

SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])

ALNUM = string.ascii_letters + string.digits
B62 = st.text(alphabet=ALNUM, min_size=1)


def tail(alphabet: str, lo: int, hi: int) -> st.SearchStrategy[str]:
    return st.text(alphabet=alphabet, min_size=lo, max_size=hi)


def mixed_token(lo: int, hi: int) -> st.SearchStrategy[str]:
    """Random base-62 tokens with at least one upper, one lower case letter and one digit."""
    return st.tuples(
        tail(ALNUM, lo - 3, hi - 3),
        st.sampled_from(string.ascii_uppercase),
        st.sampled_from(string.ascii_lowercase),
        st.sampled_from(string.digits),
        st.randoms(use_true_random=False),
    ).map(lambda t: "".join(t[4].sample(t[0] + t[1] + t[2] + t[3], len(t[0]) + 3)))


PROVIDER_KEYS = st.one_of(
    st.builds(lambda t: "sk-" + t, tail(ALNUM + "_-", 20, 60)),
    st.builds(lambda t: "sk-proj-" + t, tail(ALNUM + "_-", 20, 160)),
    st.builds(lambda t: "sk-ant-api03-" + t, tail(ALNUM + "_-", 20, 95)),
    st.builds(lambda t: "hf_" + t, tail(ALNUM, 34, 34)),
    st.builds(lambda t: "AIza" + t, tail(ALNUM + "_-", 35, 35)),
    st.builds(lambda t: "gsk_" + t, tail(ALNUM, 52, 52)),
    st.builds(lambda t: "xai-" + t, tail(ALNUM, 80, 80)),
    st.builds(lambda t: "ghp_" + t, tail(ALNUM, 36, 36)),
    st.builds(lambda t: "AKIA" + t, tail(string.ascii_uppercase + string.digits, 16, 16)),
    mixed_token(24, 64),  # a generic long token
)

CONTEXTS = [
    "Incorrect API key provided: {}. You can find your API key at https://platform.openai.com.",
    "openai.AuthenticationError: Error code: 401 - {{'error': {{'message': 'bad key {}'}}}}",
    "Authorization: Bearer {}\n",
    "{}",
    "key={}",
    '{{"api_key": "{}"}}',
]


def assert_masked(template: str, secret: str) -> None:
    before, _, after = template.partition("{}")
    before, after = before.replace("{{", "{").replace("}}", "}"), after.replace("}}", "}")
    # What is kept of the text around the secret cannot contain it by chance.
    assume(secret not in before and secret not in after)
    out = redact_text(before + secret + after)
    assert secret not in out, out
    assert MASK in out


@SETTINGS
@given(key=PROVIDER_KEYS, template=st.sampled_from(CONTEXTS))
def test_provider_keys_never_survive(key, template):
    assert_masked(template, key)


@SETTINGS
@given(key=PROVIDER_KEYS)
def test_provider_keys_are_refused_as_api_key_env(key):
    assert not is_env_var_name(key)


@SETTINGS
@given(
    name=st.text(alphabet=string.ascii_uppercase, min_size=1, max_size=12),
    words=st.lists(
        st.sampled_from(["API", "KEY", "TOKEN", "OPENAI", "HF", "2", "PROD"]), max_size=4
    ),
)
def test_variable_names_are_accepted(name, words):
    assert is_env_var_name("_".join([name, *words]))


# A password pasted raw: anything printable but spaces, quotes and angle brackets ("@", "/",
# ":", "?" and "#" included); the user has no "@", ":" or "/".
PASSWORD = tail(string.ascii_letters + string.digits + "@/:?#!$%&()*+,;=~.-_[]{}|^`\\", 8, 40)
USER = tail(string.ascii_letters + string.digits + "._-", 1, 12)
HOST = st.sampled_from(["127.0.0.1:8000", "llm.example.org", "[::1]:11434", "h"])
PATH = st.sampled_from(["", "/", "/v1", "/openai/deployments/gpt-4o"])


@SETTINGS
@given(user=USER, password=PASSWORD, host=HOST, path=PATH)
def test_url_passwords_never_survive(user, password, host, path):
    assume("*" not in password)
    before, after = f"POST http://{user}:", f"@{host}{path} failed"
    assume(password not in before and password not in after)
    out = redact_text(before + password + after)
    assert password not in out
    assert out.startswith("POST http://***@")


SECRET_PARAMS = st.sampled_from(
    [
        "key",
        "api-key",
        "api_key",
        "apikey",
        "token",
        "access_token",
        "auth",
        "secret",
        "client_secret",
        "password",
        "sig",
        "signature",
        "X-Amz-Signature",
        "session",
    ]
)
QUERY_VALUE = tail(ALNUM + "-._~%+/=", 6, 40)


@SETTINGS
@given(
    name=SECRET_PARAMS,
    value=QUERY_VALUE,
    host=HOST,
    path=PATH,
    other=st.sampled_from(["", "&api-version=2024-06-01", "&model=m"]),
    first=st.booleans(),
)
def test_secret_query_values_never_survive(name, value, host, path, other, first):
    url = (
        f"https://{host}{path}?{name}={value}{other}"
        if first
        else (f"https://{host}{path}?x=1&{name}={value}{other}")
    )
    before, _, after = url.partition(value)
    assume(value not in before and value not in after)
    assert value not in redact_text(f"request to {url} timed out")
    # In a record, a base_url gets every query value masked but api-version.
    masked = redact({"base_url": url})["base_url"]
    assert value not in masked
    if "api-version" in other:
        assert "api-version=2024-06-01" in masked


@SETTINGS
@given(value=QUERY_VALUE, name=st.text(alphabet=string.ascii_lowercase, min_size=1, max_size=8))
def test_redact_url_masks_every_query_value(value, name):
    url = f"http://h/v1?{name}={value}"
    assume(value not in f"http://h/v1?{name}=")
    assert value not in redact_url(url)


@SETTINGS
@given(value=st.text(alphabet=string.printable.strip().replace("*", ""), min_size=8, max_size=40))
def test_the_value_of_a_key_variable_never_survives(value):
    """Whatever the key looks like, the value of the variable that holds it is masked."""
    template = "Incorrect API key provided: {}. See the docs."
    before, _, after = template.partition("{}")
    assume(value not in before and value not in after and value[0] not in "/.~")
    old = os.environ.get("OPENFMNAV_TEST_API_KEY")
    os.environ["OPENFMNAV_TEST_API_KEY"] = value
    try:
        assert value not in redact_text(before + value + after)
        assert value not in str(redact({"traceback": before + value + after}))
    finally:
        if old is None:
            del os.environ["OPENFMNAV_TEST_API_KEY"]
        else:
            os.environ["OPENFMNAV_TEST_API_KEY"] = old


@pytest.mark.parametrize(
    "text",
    [
        "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855",  # a content hash
        "http://127.0.0.1:8080/v1 (model 'gpt-4o')",
        "hf_hub_download failed; see scikit-learn docs",
        "Key: the bed is in the bedroom",
        "prompt_tokens=10 max_tokens: 512",
        'File "/work/main/src/openfmnav/eval/worker.py", line 359, in worker_run',
    ],
)
def test_ordinary_text_is_kept(text):
    assert redact_text(text) == text
