"""Secrets never reach disk: a server that answers 401 and echoes the key it was sent, a key in
the base_url's query string or userinfo, run through the eval path (records, run.json, logs)."""

from __future__ import annotations

import json
import logging
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

import pytest
from toy_world import toy_episodes

from openfmnav.eval.runner import RunSpec, evaluate

pytestmark = pytest.mark.reliability


class EchoingServer:
    """127.0.0.1 only: every request gets HTTP 401 with the bearer key in the body, as OpenAI's
    own server words it ("Incorrect API key provided: ...")."""

    def __init__(self) -> None:
        self.keys: list[str] = []
        server = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args: object) -> None:
                pass

            def do_POST(self) -> None:  # noqa: N802 - http.server API
                self.rfile.read(int(self.headers.get("Content-Length", 0)))
                key = self.headers.get("Authorization", "").removeprefix("Bearer ")
                server.keys.append(key)
                body = {
                    "error": {
                        "message": f"Incorrect API key provided: {key}. You can find your API "
                        "key at https://platform.openai.com/account/api-keys.",
                        "type": "invalid_request_error",
                        "code": "invalid_api_key",
                    }
                }
                data = json.dumps(body).encode()
                self.send_response(401)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.httpd.daemon_threads = True
        self.httpd.timeout = 5
        threading.Thread(target=self.httpd.serve_forever, daemon=True).start()
        self.port = self.httpd.server_address[1]

    def close(self) -> None:
        self.httpd.shutdown()
        self.httpd.server_close()


@pytest.fixture
def echoing_server():
    server = EchoingServer()
    yield server
    server.close()


def run_against(base_url: str, out: Path, monkeypatch) -> None:
    pytest.importorskip("openai", reason='needs the openai extra: pip install -e ".[openai]"')
    monkeypatch.syspath_prepend(str(Path(__file__).parent))
    spec = RunSpec(
        agent="toy",
        builder="_outage_builder:build",
        seed=1,
        options={"base_url": base_url},
        config={"foundation": {"propose": {"base_url": base_url}}},
    )
    res = evaluate(spec, toy_episodes(2), out, episodes_source="toy2", progress=False)
    assert res.summary["n_errors"] == 2  # every episode refused with 401


def disk_text(out: Path) -> str:
    return "\n".join(p.read_text() for p in sorted(out.iterdir()) if p.is_file())


@pytest.mark.parametrize(
    "key",
    [
        "sk-proj-" + "Ab3dE5fG7hJ9" * 4,  # OpenAI project key
        "sk-ant-api03-" + "x9Y8z7W6" * 5,  # Anthropic
        "sk-abc12",  # a short key no shape rule would catch
        "my-own-server-password",  # no provider shape at all
    ],
)
def test_a_key_echoed_in_a_401_body_is_not_in_the_record(
    echoing_server, tmp_path, monkeypatch, caplog, key
):
    monkeypatch.setenv("OPENAI_API_KEY", key)
    out = tmp_path / "run"
    with caplog.at_level(logging.DEBUG):
        run_against(f"http://127.0.0.1:{echoing_server.port}/v1", out, monkeypatch)
    assert echoing_server.keys and set(echoing_server.keys) == {key}  # it was sent
    records = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]
    assert all(r["status"] == "error" for r in records)
    tb = records[0]["traceback"]
    assert "Incorrect API key provided: ***" in tb and "HTTP 401" in records[0]["error"]
    assert key not in disk_text(out)
    assert key not in caplog.text  # the log lines name the server, never the key


def test_a_key_in_the_query_or_userinfo_of_base_url_is_masked_everywhere(
    echoing_server, tmp_path, monkeypatch, capsys
):
    monkeypatch.setenv("OPENAI_API_KEY", "x")
    secrets = ["QueryKey123", "AccessTok456", "p@ss/w@rd:9"]
    base = (
        f"http://bob:{secrets[2]}@127.0.0.1:{echoing_server.port}/v1"
        f"?key={secrets[0]}&access_token={secrets[1]}&api-version=2024-06-01"
    )
    out = tmp_path / "run"
    run_against(base, out, monkeypatch)
    text = disk_text(out)
    for s in secrets:
        assert s not in text, s
    run = json.loads((out / "run.json").read_text())
    assert run["config"]["foundation"]["propose"]["base_url"] == (
        f"http://***@127.0.0.1:{echoing_server.port}/v1?key=***&access_token=***"
        "&api-version=2024-06-01"
    )
    err = json.loads((out / "episodes.jsonl").read_text().splitlines()[0])["error"]
    assert f"http://***@127.0.0.1:{echoing_server.port}/v1?key=***" in err
    captured = capsys.readouterr()
    for s in secrets:
        assert s not in captured.err and s not in captured.out


@pytest.mark.parametrize(
    "name",
    [
        "hf_" + "aBcD1234eFgH5678iJkL9012mNoP3456qr",  # Hugging Face token
        "AIzaSyA" + "1b2C3d4E5f6G7h8I9j0KlMnOpQrStUv",  # Google
        "sk_live_" + "4eC39HqLyjWDarjtT1zdp7dc",  # Stripe
        "AKIAIOSFODNN7EXAMPLE",  # AWS access key id
        "Zx81Hq0pLmWv3RtYbN6sKd2JfGc9",  # generic mixed token
    ],
)
def test_a_key_pasted_into_api_key_env_is_refused_without_echo(name):
    from openfmnav.config import ConfigError, config_from_dict

    cfg = {"foundation": {"propose": {"backend": "openai", "model": "m", "api_key_env": name}}}
    with pytest.raises(ConfigError) as info:
        config_from_dict(cfg)
    text = str(info.value)
    assert "must be the name of an environment variable" in text and name not in text


@pytest.mark.parametrize("name", ["OPENAI_API_KEY", "HF_TOKEN", "MY_LLM_KEY_2", "AZURE_KEY"])
def test_variable_names_are_accepted(name):
    from openfmnav.config import config_from_dict

    cfg = {"foundation": {"propose": {"backend": "openai", "model": "m", "api_key_env": name}}}
    assert config_from_dict(cfg).foundation.propose.api_key_env == name
