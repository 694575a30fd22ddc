//! A small PDF reader for the sheet tests: enough of ISO 32000-1 to read back what `sheets.pdf`
//! draws. It parses the indirect objects (§7.3: numbers, names, strings, arrays, dictionaries,
//! references, streams; FlateDecode streams inflated), walks the page tree in order (§7.7.3),
//! and runs each page's content stream (§8.4, §8.5) with its current transformation matrix:
//! `q`/`Q` save and restore it, `a b c d e f cm` pre-multiplies it, `Do` on a form XObject
//! (§8.10) applies its `/Matrix` and runs its stream. Path points are mapped to page space
//! (x' = a·x + c·y + e, y' = b·x + d·y + f) and every painted path is reported as its
//! bounding box in points. Text is only counted: each text-showing operator (`Tj`, `TJ`, `'`,
//! `"`, §9.4.3).

use std::collections::HashMap;

/// A PDF object.
#[derive(Debug, Clone, PartialEq)]
pub enum Obj {
    Num(f64),
    Name(String),
    Str(Vec<u8>),
    Arr(Vec<Obj>),
    Dict(HashMap<String, Obj>),
    Ref(u32),
    Other(String),
}

impl Obj {
    fn dict(&self) -> &HashMap<String, Obj> {
        match self {
            Obj::Dict(d) => d,
            o => panic!("not a dictionary: {o:?}"),
        }
    }
    fn num(&self) -> f64 {
        match self {
            Obj::Num(v) => *v,
            o => panic!("not a number: {o:?}"),
        }
    }
    fn nums(&self) -> Vec<f64> {
        match self {
            Obj::Arr(v) => v.iter().map(Obj::num).collect(),
            o => panic!("not an array: {o:?}"),
        }
    }
}

/// A painted path: its bounding box in page points `[x0, y0, x1, y1]`.
pub type Bbox = [f64; 4];

/// One page as read back.
#[derive(Debug, Clone)]
pub struct Page {
    /// `/MediaBox`, points.
    pub media_box: [f64; 4],
    /// Every painted path, in page points.
    pub paths: Vec<Bbox>,
    /// Text-showing operators run (text kept as text, not drawn as glyph outlines).
    pub texts: usize,
}

/// What a content stream paints.
#[derive(Default)]
struct Painted {
    paths: Vec<Bbox>,
    texts: usize,
}

/// The whole document: its pages in page-tree order.
pub fn read(pdf: &[u8]) -> Vec<Page> {
    let objs = objects(pdf);
    let catalog = objs
        .values()
        .find(|(d, _)| matches!(d, Obj::Dict(m) if m.get("Type") == Some(&Obj::Name("Catalog".into()))))
        .expect("a catalog");
    let root = resolve(&objs, &catalog.0.dict()["Pages"]);
    let mut pages = Vec::new();
    walk_tree(&objs, root, &mut pages);
    pages
}

type Objects = HashMap<u32, (Obj, Vec<u8>)>;

fn resolve<'a>(objs: &'a Objects, o: &'a Obj) -> &'a Obj {
    match o {
        Obj::Ref(n) => &objs.get(n).unwrap_or_else(|| panic!("no object {n}")).0,
        o => o,
    }
}

fn walk_tree(objs: &Objects, node: &Obj, out: &mut Vec<Page>) {
    let d = node.dict();
    match &d["Type"] {
        Obj::Name(t) if t == "Pages" => {
            let Obj::Arr(kids) = resolve(objs, &d["Kids"]) else {
                panic!("Kids is not an array")
            };
            for k in kids {
                walk_tree(objs, resolve(objs, k), out);
            }
        }
        Obj::Name(t) if t == "Page" => {
            let mb = resolve(objs, &d["MediaBox"]).nums();
            let res = resolve(objs, &d["Resources"]).clone();
            let mut painted = Painted::default();
            let Obj::Ref(c) = d["Contents"] else {
                panic!("Contents is not a reference")
            };
            let content = &objs[&c].1;
            run(objs, content, &res, IDENTITY, &mut painted);
            out.push(Page {
                media_box: [mb[0], mb[1], mb[2], mb[3]],
                paths: painted.paths,
                texts: painted.texts,
            });
        }
        t => panic!("page tree node of type {t:?}"),
    }
}

const IDENTITY: [f64; 6] = [1.0, 0.0, 0.0, 1.0, 0.0, 0.0];

/// m × ctm: the matrix `m` applied first, then `ctm` (PDF row-vector convention).
fn mul(m: [f64; 6], ctm: [f64; 6]) -> [f64; 6] {
    let [a, b, c, d, e, f] = m;
    let [a2, b2, c2, d2, e2, f2] = ctm;
    [
        a * a2 + b * c2,
        a * b2 + b * d2,
        c * a2 + d * c2,
        c * b2 + d * d2,
        e * a2 + f * c2 + e2,
        e * b2 + f * d2 + f2,
    ]
}

fn apply(m: [f64; 6], x: f64, y: f64) -> [f64; 2] {
    [m[0] * x + m[2] * y + m[4], m[1] * x + m[3] * y + m[5]]
}

/// Run a content stream with resources `res` under `ctm`, collecting painted paths and texts.
fn run(objs: &Objects, content: &[u8], res: &Obj, ctm: [f64; 6], out: &mut Painted) {
    let mut lex = Lexer::new(content);
    let mut stack: Vec<[f64; 6]> = Vec::new();
    let mut ctm = ctm;
    let mut args: Vec<Obj> = Vec::new();
    let mut path: Vec<[f64; 2]> = Vec::new();
    while let Some(tok) = lex.object() {
        let Obj::Other(op) = tok else {
            args.push(tok);
            continue;
        };
        let n: Vec<f64> = args
            .iter()
            .filter_map(|a| if let Obj::Num(v) = a { Some(*v) } else { None })
            .collect();
        match op.as_str() {
            "q" => stack.push(ctm),
            "Q" => ctm = stack.pop().expect("balanced q/Q"),
            "cm" => ctm = mul([n[0], n[1], n[2], n[3], n[4], n[5]], ctm),
            "m" | "l" => path.push(apply(ctm, n[0], n[1])),
            "c" => {
                for k in 0..3 {
                    path.push(apply(ctm, n[2 * k], n[2 * k + 1]));
                }
            }
            "v" | "y" => {
                path.push(apply(ctm, n[0], n[1]));
                path.push(apply(ctm, n[2], n[3]));
            }
            "re" => {
                let (x, y, w, h) = (n[0], n[1], n[2], n[3]);
                for (px, py) in [(x, y), (x + w, y), (x + w, y + h), (x, y + h)] {
                    path.push(apply(ctm, px, py));
                }
            }
            "f" | "F" | "f*" | "S" | "s" | "B" | "B*" | "b" | "b*" | "n" => {
                if !path.is_empty() && op != "n" {
                    out.paths.push(bbox(&path));
                }
                path.clear();
            }
            "Tj" | "TJ" | "'" | "\"" => out.texts += 1,
            "Do" => {
                let Some(Obj::Name(name)) = args.first() else {
                    panic!("Do without a name")
                };
                form(objs, res, name, ctm, out);
            }
            _ => {}
        }
        args.clear();
    }
}

/// Run the form XObject `name` of `res`.
fn form(objs: &Objects, res: &Obj, name: &str, ctm: [f64; 6], out: &mut Painted) {
    let xo = resolve(objs, &resolve(objs, res).dict()["XObject"]).dict();
    let Obj::Ref(r) = xo[name] else {
        panic!("XObject {name} is not a reference")
    };
    let (dict, data) = &objs[&r];
    let d = dict.dict();
    let m = d.get("Matrix").map_or(IDENTITY, |m| {
        let v = m.nums();
        [v[0], v[1], v[2], v[3], v[4], v[5]]
    });
    let inner = d
        .get("Resources")
        .cloned()
        .unwrap_or(Obj::Dict(HashMap::new()));
    run(objs, data, &inner, mul(m, ctm), out);
}

fn bbox(p: &[[f64; 2]]) -> Bbox {
    let mut b = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for q in p {
        b = [
            b[0].min(q[0]),
            b[1].min(q[1]),
            b[2].max(q[0]),
            b[3].max(q[1]),
        ];
    }
    b
}

/// Every `N G obj ... endobj`: its object and, for a stream, its (inflated) data.
fn objects(pdf: &[u8]) -> Objects {
    let mut out = HashMap::new();
    let mut lex = Lexer::new(pdf);
    let mut last: Vec<Obj> = Vec::new();
    while let Some(tok) = lex.object() {
        if tok != Obj::Other("obj".into()) {
            last.push(tok);
            if last.len() > 2 {
                last.remove(0);
            }
            continue;
        }
        let Some(Obj::Num(id)) = last.first() else {
            panic!("obj without a number")
        };
        let id = *id as u32;
        let obj = lex.object().expect("an object after obj");
        let mut data = Vec::new();
        lex.skip_ws();
        if lex.rest().starts_with(b"stream") {
            lex.pos += b"stream".len();
            if lex.rest().starts_with(b"\r\n") {
                lex.pos += 2;
            } else if lex.rest().starts_with(b"\n") {
                lex.pos += 1;
            }
            let len = resolve_len(&obj);
            data = lex.rest()[..len].to_vec();
            lex.pos += len;
            if obj.dict().get("Filter") == Some(&Obj::Name("FlateDecode".into())) {
                data = miniz_oxide::inflate::decompress_to_vec_zlib(&data).expect("inflate");
            }
        }
        out.insert(id, (obj, data));
        last.clear();
    }
    out
}

fn resolve_len(o: &Obj) -> usize {
    match o.dict().get("Length") {
        Some(Obj::Num(v)) => *v as usize,
        other => panic!("stream /Length {other:?} (only direct lengths are read)"),
    }
}

/// Tokens and objects of PDF syntax.
struct Lexer<'a> {
    s: &'a [u8],
    pos: usize,
}

fn is_delim(c: u8) -> bool {
    b"()<>[]{}/%".contains(&c)
}

impl<'a> Lexer<'a> {
    fn new(s: &'a [u8]) -> Self {
        Lexer { s, pos: 0 }
    }
    fn rest(&self) -> &'a [u8] {
        &self.s[self.pos..]
    }
    fn skip_ws(&mut self) {
        while self.pos < self.s.len() {
            let c = self.s[self.pos];
            if c.is_ascii_whitespace() || c == 0 {
                self.pos += 1;
            } else if c == b'%' {
                while self.pos < self.s.len() && self.s[self.pos] != b'\n' {
                    self.pos += 1;
                }
            } else {
                break;
            }
        }
    }
    fn word(&mut self) -> String {
        let start = self.pos;
        while self.pos < self.s.len() {
            let c = self.s[self.pos];
            if c.is_ascii_whitespace() || is_delim(c) {
                break;
            }
            self.pos += 1;
        }
        String::from_utf8_lossy(&self.s[start..self.pos]).into_owned()
    }
    /// The next object or operator; `None` at the end.
    fn object(&mut self) -> Option<Obj> {
        self.skip_ws();
        let c = *self.s.get(self.pos)?;
        Some(match c {
            b'/' => {
                self.pos += 1;
                Obj::Name(self.word())
            }
            b'(' => Obj::Str(self.literal()),
            b'<' if self.s.get(self.pos + 1) == Some(&b'<') => {
                self.pos += 2;
                let mut d = HashMap::new();
                loop {
                    self.skip_ws();
                    if self.rest().starts_with(b">>") {
                        self.pos += 2;
                        break;
                    }
                    let Some(Obj::Name(k)) = self.object() else {
                        panic!("dictionary key is not a name")
                    };
                    let v = self.value();
                    d.insert(k, v);
                }
                Obj::Dict(d)
            }
            b'<' => {
                let end = self.pos + self.rest().iter().position(|&b| b == b'>')?;
                let hex = self.s[self.pos + 1..end].to_vec();
                self.pos = end + 1;
                Obj::Str(hex)
            }
            b'[' => {
                self.pos += 1;
                let mut v = Vec::new();
                loop {
                    self.skip_ws();
                    if self.rest().starts_with(b"]") {
                        self.pos += 1;
                        break;
                    }
                    v.push(self.value());
                }
                Obj::Arr(v)
            }
            b']' | b'>' | b')' | b'{' | b'}' => {
                self.pos += 1;
                Obj::Other((c as char).to_string())
            }
            _ => {
                let w = self.word();
                match w.parse::<f64>() {
                    Ok(v) => Obj::Num(v),
                    Err(_) => Obj::Other(w),
                }
            }
        })
    }
    /// An object inside a dictionary or array: `N G R` is a reference.
    fn value(&mut self) -> Obj {
        let o = self.object().expect("a value");
        if let Obj::Num(n) = o {
            let save = self.pos;
            if let (Some(Obj::Num(_)), Some(Obj::Other(r))) = (self.object(), self.object()) {
                if r == "R" {
                    return Obj::Ref(n as u32);
                }
            }
            self.pos = save;
        }
        o
    }
    /// A literal string `( ... )` with nested parentheses and backslash escapes.
    fn literal(&mut self) -> Vec<u8> {
        self.pos += 1;
        let mut depth = 1;
        let mut out = Vec::new();
        while self.pos < self.s.len() {
            let c = self.s[self.pos];
            self.pos += 1;
            match c {
                b'\\' => {
                    if let Some(&n) = self.s.get(self.pos) {
                        out.push(n);
                        self.pos += 1;
                    }
                }
                b'(' => {
                    depth += 1;
                    out.push(c);
                }
                b')' => {
                    depth -= 1;
                    if depth == 0 {
                        break;
                    }
                    out.push(c);
                }
                _ => out.push(c),
            }
        }
        out
    }
}
