//! Who may talk to the server: the `Origin` check on the WebSocket upgrade and on every request
//! that could change something, and the optional access token.
//!
//! A browser sends `Origin` with every WebSocket upgrade and every non-GET request, and a page
//! cannot forge it; so a request from a page of another site (cross-site WebSocket hijacking) is
//! refused with 403 unless its origin is the server's own address or one given by `--allow-origin`.
//! The server's own address is the one the connection was accepted on (`http://IP:PORT`, and on
//! loopback `http://localhost:PORT` too); a name that resolves to it is not enough (DNS rebinding).
//! A request without `Origin` comes from a program, not a page: it is allowed from a loopback peer
//! only. With a token (`--token`), `/ws` and `/api/*` also need it, as `?token=…` or an
//! `Authorization: token …` header; the page's own files are served without one.

use std::net::SocketAddr;

use axum::extract::connect_info::Connected;
use axum::http::{HeaderMap, Method, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::serve::IncomingStream;
use rand::Rng as _;

/// Who may connect, besides the server's own origin.
#[derive(Debug, Clone, Default)]
pub struct Access {
    /// The token `/ws` and `/api/*` need; `None`: no token.
    pub token: Option<String>,
    /// Further origins allowed (`--allow-origin`), as a browser writes them: `http://host:port`.
    pub allowed_origins: Vec<String>,
}

/// The two ends of a connection, recorded when it is accepted.
#[derive(Debug, Clone, Copy)]
pub struct Peer {
    /// The server's address the connection came in on (`None` if the socket could not say).
    pub local: Option<SocketAddr>,
    /// The client's address.
    pub remote: SocketAddr,
}

impl Connected<IncomingStream<'_, tokio::net::TcpListener>> for Peer {
    fn connect_info(stream: IncomingStream<'_, tokio::net::TcpListener>) -> Self {
        Peer {
            local: stream.io().local_addr().ok(),
            remote: *stream.remote_addr(),
        }
    }
}

/// A fresh random token: 24 bytes from the operating system's generator, as hex.
pub fn random_token() -> String {
    let bytes: [u8; 24] = rand::rng().random();
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The origins a page served by this server has when the connection came in on `local`.
pub fn own_origins(local: SocketAddr) -> Vec<String> {
    let port = local.port();
    let mut hosts = vec![match local {
        SocketAddr::V4(a) => a.ip().to_string(),
        SocketAddr::V6(a) => format!("[{}]", a.ip()),
    }];
    if local.ip().is_loopback() {
        hosts.extend(["localhost".to_string(), "127.0.0.1".to_string(), "[::1]".to_string()]);
    }
    let mut origins = Vec::new();
    for host in hosts {
        origins.push(format!("http://{host}:{port}"));
        if port == 80 {
            origins.push(format!("http://{host}"));
        }
    }
    origins
}

/// Whether `origin` is one this server answers, for a connection that came in on `local`.
fn origin_allowed(origin: &str, local: Option<SocketAddr>, access: &Access) -> bool {
    let own = local.map(own_origins).unwrap_or_default();
    own.iter()
        .chain(&access.allowed_origins)
        .any(|o| o.trim_end_matches('/').eq_ignore_ascii_case(origin))
}

/// The token a request carries, in its query (`token=`) or an `Authorization: token …` header.
fn request_token<'a>(query: Option<&'a str>, headers: &'a HeaderMap) -> Option<&'a str> {
    let from_query = query.and_then(|q| {
        q.split('&')
            .filter_map(|pair| pair.split_once('='))
            .find(|(k, _)| *k == "token")
            .map(|(_, v)| v)
    });
    let from_header = headers
        .get(header::AUTHORIZATION)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.strip_prefix("token ").or_else(|| v.strip_prefix("Bearer ")));
    from_query.or(from_header)
}

/// Compares in time independent of where the strings first differ.
fn same_secret(a: &str, b: &str) -> bool {
    a.len() == b.len() && a.bytes().zip(b.bytes()).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

pub(super) fn forbidden(why: String) -> Response {
    (StatusCode::FORBIDDEN, why).into_response()
}

/// Why a request may not go on, or `None` when it may.
pub fn refusal(
    method: &Method,
    path: &str,
    query: Option<&str>,
    headers: &HeaderMap,
    peer: Option<Peer>,
    access: &Access,
) -> Option<String> {
    let upgrade = headers
        .get(header::UPGRADE)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|v| v.eq_ignore_ascii_case("websocket"));
    let changes = upgrade || path == "/ws" || !matches!(*method, Method::GET | Method::HEAD | Method::OPTIONS);
    if changes {
        match headers.get(header::ORIGIN).map(|v| v.to_str()) {
            Some(Ok(origin)) => {
                if !origin_allowed(origin, peer.and_then(|p| p.local), access) {
                    return Some(format!(
                        "origin {origin:?} is not this server's; start it with --allow-origin {origin} to allow it"
                    ));
                }
            }
            Some(Err(_)) => return Some("the Origin header is not text".to_string()),
            None => {
                if !peer.is_some_and(|p| p.remote.ip().is_loopback()) {
                    return Some("a request without an Origin header is allowed from this machine only".to_string());
                }
            }
        }
    }
    let needs_token = path == "/ws" || path.starts_with("/api/") || changes;
    if let Some(token) = &access.token
        && needs_token
        && !request_token(query, headers).is_some_and(|t| same_secret(t, token))
    {
        return Some("this server needs its access token: open the URL it printed (…?token=…)".to_string());
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn headers(pairs: &[(&'static str, &str)]) -> HeaderMap {
        let mut h = HeaderMap::new();
        for (k, v) in pairs {
            h.insert(*k, v.parse().expect("header value"));
        }
        h
    }

    fn peer(local: &str, remote: &str) -> Option<Peer> {
        Some(Peer {
            local: Some(local.parse().expect("addr")),
            remote: remote.parse().expect("addr"),
        })
    }

    #[test]
    fn origins_are_the_servers_own_or_allowed() {
        let access = Access::default();
        let local = peer("127.0.0.1:8080", "127.0.0.1:5000");
        let ws = |origin: &str| headers(&[("upgrade", "websocket"), ("origin", origin)]);
        for good in [
            "http://127.0.0.1:8080",
            "http://localhost:8080",
            "http://LOCALHOST:8080",
        ] {
            assert_eq!(
                refusal(&Method::GET, "/ws", None, &ws(good), local, &access),
                None,
                "{good}"
            );
        }
        for bad in [
            "http://evil.example",
            "http://127.0.0.1:8081",
            "https://localhost:8080",
            "null",
        ] {
            assert!(
                refusal(&Method::GET, "/ws", None, &ws(bad), local, &access).is_some(),
                "{bad}"
            );
        }
        let access = Access {
            allowed_origins: vec!["http://tablet.lan:8080".into()],
            ..Access::default()
        };
        assert_eq!(
            refusal(&Method::GET, "/ws", None, &ws("http://tablet.lan:8080"), local, &access),
            None
        );
        // A plain page load is not checked; a POST is.
        assert_eq!(
            refusal(
                &Method::GET,
                "/",
                None,
                &headers(&[("origin", "http://evil.example")]),
                local,
                &access
            ),
            None
        );
        assert!(
            refusal(
                &Method::POST,
                "/x",
                None,
                &headers(&[("origin", "http://evil.example")]),
                local,
                &access
            )
            .is_some()
        );
    }

    #[test]
    fn no_origin_only_from_loopback_and_the_token_is_needed_when_set() {
        let access = Access::default();
        let ws = headers(&[("upgrade", "websocket")]);
        assert_eq!(
            refusal(
                &Method::GET,
                "/ws",
                None,
                &ws,
                peer("127.0.0.1:80", "127.0.0.1:9"),
                &access
            ),
            None
        );
        assert!(
            refusal(
                &Method::GET,
                "/ws",
                None,
                &ws,
                peer("10.0.0.2:80", "10.0.0.7:9"),
                &access
            )
            .is_some()
        );
        assert!(refusal(&Method::GET, "/ws", None, &ws, None, &access).is_some());
        let access = Access {
            token: Some("s3cret".into()),
            ..Access::default()
        };
        let local = peer("127.0.0.1:80", "127.0.0.1:9");
        assert!(refusal(&Method::GET, "/ws", None, &ws, local, &access).is_some());
        assert!(refusal(&Method::GET, "/ws", Some("token=wrong"), &ws, local, &access).is_some());
        assert_eq!(
            refusal(&Method::GET, "/ws", Some("a=1&token=s3cret"), &ws, local, &access),
            None
        );
        let auth = headers(&[("upgrade", "websocket"), ("authorization", "token s3cret")]);
        assert_eq!(refusal(&Method::GET, "/ws", None, &auth, local, &access), None);
        assert!(refusal(&Method::GET, "/api/health", None, &HeaderMap::new(), local, &access).is_some());
        assert_eq!(
            refusal(&Method::GET, "/main.js", None, &HeaderMap::new(), local, &access),
            None
        );
        assert_eq!(random_token().len(), 48);
        assert_ne!(random_token(), random_token());
    }
}
