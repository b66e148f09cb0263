//! Every loop of a user's shader bounded: whether a loop ends cannot be decided, so each
//! iteration of every loop counts into one per-invocation counter and every loop breaks
//! once it passes [`LOOP_ITERATION_LIMIT`]. A vertex thus runs at most that many loop
//! iterations in all, however loops nest; the wrapper writes the count out, so a shader
//! that reached the limit is refused rather than graded.

use naga::{BinaryOperator, Block, Expression, Handle, Literal, Module, Span, Statement};

/// The most loop iterations one vertex may run, all loops together: far beyond a vertex
/// shader's lights or helper loops, small enough that a mesh's worth returns at once.
pub const LOOP_ITERATION_LIMIT: u32 = 4096;

/// The counter's name in the generated prelude of both languages.
const COUNTER: &str = "shading_study_iterations";

/// Puts the counter's check at the top of every loop body in every function.
pub(super) fn bound_loops(module: &mut Module) -> Result<(), String> {
    let counter =
        module.global_variables.iter().find(|(_, g)| g.name.as_deref() == Some(COUNTER)).map(|(h, _)| h).ok_or_else(
            || format!("the generated prelude lost `{COUNTER}` (a name the user's shader must not reuse)"),
        )?;
    for (_, function) in module.functions.iter_mut() {
        bound_block(&mut function.body, &mut function.expressions, counter);
    }
    for entry in &mut module.entry_points {
        bound_block(&mut entry.function.body, &mut entry.function.expressions, counter);
    }
    Ok(())
}

fn bound_block(block: &mut Block, expressions: &mut naga::Arena<Expression>, counter: Handle<naga::GlobalVariable>) {
    for (statement, _) in block.span_iter_mut() {
        match statement {
            Statement::Loop { body, continuing, .. } => {
                bound_block(body, expressions, counter);
                bound_block(continuing, expressions, counter);
                let check = counting(expressions, counter);
                body.splice(0..0, check);
            }
            Statement::Block(inner) => bound_block(inner, expressions, counter),
            Statement::If { accept, reject, .. } => {
                bound_block(accept, expressions, counter);
                bound_block(reject, expressions, counter);
            }
            Statement::Switch { cases, .. } => {
                for case in cases {
                    bound_block(&mut case.body, expressions, counter);
                }
            }
            _ => {}
        }
    }
}

/// `counter += 1; if counter > LIMIT { break; }` as statements over new expressions.
fn counting(expressions: &mut naga::Arena<Expression>, counter: Handle<naga::GlobalVariable>) -> Block {
    let span = Span::UNDEFINED;
    let pointer = expressions.append(Expression::GlobalVariable(counter), span);
    let one = expressions.append(Expression::Literal(Literal::U32(1)), span);
    let limit = expressions.append(Expression::Literal(Literal::U32(LOOP_ITERATION_LIMIT)), span);
    let load = expressions.append(Expression::Load { pointer }, span);
    let next = expressions.append(Expression::Binary { op: BinaryOperator::Add, left: load, right: one }, span);
    let over = expressions.append(Expression::Binary { op: BinaryOperator::Greater, left: next, right: limit }, span);
    let mut block = Block::new();
    block.push(Statement::Emit(naga::Range::new_from_bounds(load, over)), span);
    block.push(Statement::Store { pointer, value: next }, span);
    let mut exit = Block::new();
    exit.push(Statement::Break, span);
    block.push(Statement::If { condition: over, accept: exit, reject: Block::new() }, span);
    block
}
