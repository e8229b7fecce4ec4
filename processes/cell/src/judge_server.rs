//! The judging page's HTTP side: one blocking loop on 127.0.0.1, requests one after
//! the other (a judgement is a file append; nothing here needs to be concurrent).
//! The page and its script are compiled in; an image is sent as its file is, and the
//! grasp is drawn over it in the browser. A request is answered only when it names
//! this server as its host (a page from elsewhere that resolves its own name to
//! 127.0.0.1 gets nothing) and a judgement only as JSON from this server's origin.

use std::io::Read;

use serde_json::{json, Value};
use tiny_http::{Header, Method, Request, Response, Server};

use crate::judge::{JudgeError, Session};

const INDEX_HTML: &str = include_str!("../assets/judge/index.html");
const JUDGE_JS: &str = include_str!("../assets/judge/judge.js");
const JUDGE_CSS: &str = include_str!("../assets/judge/judge.css");
const MAX_BODY: u64 = 4096;

pub fn bind(port: u16) -> anyhow::Result<Server> {
    Server::http(("127.0.0.1", port)).map_err(|e| {
        let hint = if port == 0 { "" } else { " (--port 0 picks a free one)" };
        anyhow::anyhow!("listening on 127.0.0.1:{port}: {e}{hint}")
    })
}

pub fn serve(server: &Server, port: u16, session: &mut Session) -> anyhow::Result<()> {
    let hosts = [format!("127.0.0.1:{port}"), format!("localhost:{port}")];
    let origins = hosts.clone().map(|h| format!("http://{h}"));
    loop {
        let request = server.recv().map_err(|e| anyhow::anyhow!("receiving a request: {e}"))?;
        let host = header(&request, "Host");
        if !host.as_deref().is_some_and(|h| hosts.iter().any(|x| x == h)) {
            tracing::warn!(host = ?host, url = request.url(), "refused: not addressed to this server");
            respond(request, text(421, &format!("this page answers at http://127.0.0.1:{port}/ only")));
            continue;
        }
        let (request, response) = route(request, session, &origins)?;
        respond(request, response);
    }
}

type Reply = Response<std::io::Cursor<Vec<u8>>>;

/// A request and its answer; `Err` only where the judgements can no longer be written.
fn route(mut request: Request, session: &mut Session, origins: &[String; 2]) -> anyhow::Result<(Request, Reply)> {
    let url = request.url().split('?').next().unwrap_or("").to_owned();
    let method = request.method().clone();
    let reply = match (method, url.as_str()) {
        (Method::Get, "/") => asset(INDEX_HTML, "text/html; charset=utf-8"),
        (Method::Get, "/judge.js") => asset(JUDGE_JS, "text/javascript; charset=utf-8"),
        (Method::Get, "/judge.css") => asset(JUDGE_CSS, "text/css; charset=utf-8"),
        (Method::Get, "/api/state") => json_reply(200, &session.state()),
        (Method::Get, path) if path.starts_with("/image/") => image(session, path),
        (Method::Post, "/api/judge") => {
            let origin = header(&request, "Origin");
            let content_type = header(&request, "Content-Type").unwrap_or_default();
            if origin.as_deref().is_some_and(|o| !origins.iter().any(|x| x == o)) || !content_type.starts_with("application/json") {
                json_reply(403, &json!({ "error": "a judgement is taken as JSON from this page only" }))
            } else {
                let mut body = String::new();
                let read = request.as_reader().take(MAX_BODY).read_to_string(&mut body);
                match (read, serde_json::from_str::<Value>(&body)) {
                    (Ok(_), Ok(v)) => judge(session, &v)?,
                    _ => json_reply(400, &json!({ "error": "expected {\"pair\": N, \"result\": \"left\" | \"right\" | \"tie\"}" })),
                }
            }
        }
        (Method::Get, "/favicon.ico") => Response::from_data(Vec::new()).with_status_code(204),
        _ => text(404, "not found"),
    };
    Ok((request, reply))
}

fn judge(session: &mut Session, v: &Value) -> anyhow::Result<Reply> {
    let (Some(index), Some(result)) = (v["pair"].as_u64(), v["result"].as_str()) else {
        return Ok(json_reply(
            400,
            &json!({ "error": "expected {\"pair\": N, \"result\": \"left\" | \"right\" | \"tie\"}" }),
        ));
    };
    if !matches!(result, "left" | "right" | "tie") {
        return Ok(json_reply(400, &json!({ "error": format!("result `{result}`: expected left, right or tie") })));
    }
    // A judgement that cannot be written ends the session: judging on would lose them.
    Ok(match session.judge(index as usize, result)? {
        Ok(()) => json_reply(200, &session.state()),
        Err(JudgeError::NoSuchPair) => json_reply(404, &json!({ "error": format!("no pair {index}"), "state": session.state() })),
        Err(JudgeError::AlreadyJudged) => json_reply(409, &json!({ "error": format!("pair {index} is judged already"), "state": session.state() })),
    })
}

/// `/image/<pair>/<left|right>`: the image file that side's grasp was predicted on.
fn image(session: &Session, path: &str) -> Reply {
    let mut parts = path.trim_start_matches("/image/").split('/');
    let (Some(index), Some(side), None) = (parts.next().and_then(|i| i.parse::<usize>().ok()), parts.next(), parts.next()) else {
        return text(404, "not found");
    };
    let Some(grasp) = session.grasp(index, side) else {
        return text(404, "no such pair or side");
    };
    match std::fs::read(&grasp.image) {
        Ok(bytes) => {
            let jpeg = grasp
                .image
                .extension()
                .is_some_and(|x| x.eq_ignore_ascii_case("jpg") || x.eq_ignore_ascii_case("jpeg"));
            Response::from_data(bytes)
                .with_header(hdr("Content-Type", if jpeg { "image/jpeg" } else { "image/png" }))
                .with_header(hdr("Cache-Control", "private, max-age=3600"))
        }
        Err(e) => {
            tracing::error!(image = %grasp.image.display(), "reading the image: {e}");
            text(500, &format!("{}: {e}", grasp.image.display()))
        }
    }
}

fn header(request: &Request, name: &'static str) -> Option<String> {
    request.headers().iter().find(|h| h.field.equiv(name)).map(|h| h.value.as_str().to_owned())
}

fn hdr(name: &str, value: &str) -> Header {
    Header::from_bytes(name.as_bytes(), value.as_bytes()).expect("a valid header")
}

fn asset(body: &str, content_type: &str) -> Reply {
    Response::from_string(body)
        .with_header(hdr("Content-Type", content_type))
        .with_header(hdr("Cache-Control", "no-store"))
        .with_header(hdr("Content-Security-Policy", "default-src 'self'; img-src 'self'; frame-ancestors 'none'"))
        .with_header(hdr("X-Content-Type-Options", "nosniff"))
}

fn json_reply(status: u16, v: &Value) -> Reply {
    Response::from_string(v.to_string())
        .with_status_code(status)
        .with_header(hdr("Content-Type", "application/json"))
        .with_header(hdr("Cache-Control", "no-store"))
}

fn text(status: u16, body: &str) -> Reply {
    Response::from_string(body)
        .with_status_code(status)
        .with_header(hdr("Content-Type", "text/plain; charset=utf-8"))
}

fn respond(request: Request, response: Reply) {
    // A browser that went away mid-answer is no error of the session's.
    if let Err(e) = request.respond(response) {
        tracing::debug!("answering: {e}");
    }
}
