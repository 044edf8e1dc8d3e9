/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | foam-bulk: bulk solids in OpenFOAM
   \\    /   O peration     |
    \\  /    A nd           | Built against OpenFOAM v1912 (openfoam.com)
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    GNU General Public License v3 or later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "bulkElastoPlasticLaw.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

const Foam::Enum<Foam::bulkElastoPlasticLaw::stiffnessType>
Foam::bulkElastoPlasticLaw::stiffnessTypeNames
({
    { stiffnessType::compaction, "compaction" },
    { stiffnessType::uniform, "uniform" },
});


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::bulkElastoPlasticLaw::bulkElastoPlasticLaw(const dictionary& dict)
:
    rhoB_(0),
    lambda_(0),
    stiffness_(stiffnessType::compaction),
    rhoS_(0),
    Gamma_(0),
    p0_(1000),
    pMin_(10),
    E_(0),
    plastic_(true),
    tanPhiBeta_(0),
    d0_(0),
    md_(0),
    rhoBLambda_(0),
    rhoB0_(0),
    peRatio_(1)
{
    read(dict);
}



// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

bool Foam::bulkElastoPlasticLaw::read(const dictionary& dict)
{
    auto bad = [&dict](const char* key, scalar value, const char* expected)
    {
        FatalIOErrorInFunction(dict)
            << "bulkStressProperties: keyword " << key << " = " << value
            << " is out of range: expected " << expected
            << exit(FatalIOError);
    };

    // Every keyword must be one of the law's: a misspelt optional one would
    // otherwise be ignored
    static const wordList known
    ({
        "rhoB", "lambda", "stiffness", "rhoS", "Gamma", "pMin", "E",
        "plasticity", "tanPhiBeta", "d0", "md", "rhoBLambda", "rhoB0", "p0"
    });
    for (const word& key : dict.toc())
    {
        if (!known.found(key))
        {
            FatalIOErrorInFunction(dict)
                << "bulkStressProperties: unknown keyword " << key
                << ": expected one of " << flatOutput(known)
                << exit(FatalIOError);
        }
    }

    rhoB_ = dict.get<scalar>("rhoB");
    lambda_ = dict.get<scalar>("lambda");
    stiffness_ = stiffnessTypeNames.getOrDefault
    (
        "stiffness", dict, stiffnessType::compaction
    );
    p0_ = dict.getOrDefault<scalar>("p0", 1000);
    plastic_ = dict.getOrDefault<bool>("plasticity", true);

    if (!(rhoB_ > 0)) bad("rhoB", rhoB_, "> 0 kg/m3");
    if (!(lambda_ > 0 && lambda_ < 1)) bad("lambda", lambda_, "> 0 and < 1");
    if (!(p0_ > 0)) bad("p0", p0_, "> 0 Pa");

    // Gamma and rhoS: the compaction stiffness, and p_e of a cohesion that
    // hardens
    md_ = plastic_ ? dict.getOrDefault<scalar>("md", 0) : 0;
    const bool needCompaction =
        stiffness_ == stiffnessType::compaction || md_ != 0;
    if (needCompaction)
    {
        rhoS_ = dict.get<scalar>("rhoS");
        Gamma_ = dict.get<scalar>("Gamma");
        if (!(rhoS_ > 0)) bad("rhoS", rhoS_, "> 0 kg/m3");
        if (!(Gamma_ > 0)) bad("Gamma", Gamma_, "> 0");
    }

    if (stiffness_ == stiffnessType::compaction)
    {
        pMin_ = dict.getOrDefault<scalar>("pMin", 0.01*p0_);
        if (!(pMin_ > 0)) bad("pMin", pMin_, "> 0 Pa");
    }
    else
    {
        E_ = dict.get<scalar>("E");
        if (!(E_ > 0)) bad("E", E_, "> 0 Pa");
    }

    if (plastic_)
    {
        tanPhiBeta_ = dict.get<scalar>("tanPhiBeta");
        d0_ = dict.get<scalar>("d0");
        if (!(tanPhiBeta_ > 0)) bad("tanPhiBeta", tanPhiBeta_, "> 0");
        if (!(d0_ >= 0)) bad("d0", d0_, ">= 0 Pa");
        if (!(md_ >= 0)) bad("md", md_, ">= 0");
    }

    peRatio_ = 1;
    if (md_ > 0)
    {
        rhoBLambda_ = dict.get<scalar>("rhoBLambda");
        rhoB0_ = dict.get<scalar>("rhoB0");
        if (!(rhoBLambda_ > 0)) bad("rhoBLambda", rhoBLambda_, "> 0 kg/m3");
        if (!(rhoB0_ > 0)) bad("rhoB0", rhoB0_, "> 0 kg/m3");
        peRatio_ = exp((rhoBLambda_ - rhoB0_)/(rhoS_*Gamma_));
    }

    return true;
}


bool Foam::bulkElastoPlasticLaw::returnToCone(symmTensor& sigma) const
{
    // p compressive positive, q = sqrt(3 J2)
    const scalar p = -tr(sigma)/3;
    const symmTensor s(dev(sigma));
    const scalar q = Foam::sqrt(scalar(1.5))*mag(s);

    // Cone (eq 3) with the cohesion of eq 6 at the p_e of the bed at rest
    const scalar pe = peRatio_*max(p, scalar(0));
    const scalar q0 = d0_ + md_*pe + p*tanPhiBeta_;

    if (q0 <= 0)
    {
        // Beyond the apex (tension): the apex, p = -d0/tan(phi_beta), q = 0
        sigma = (d0_/tanPhiBeta_)*symmTensor::I;
        return true;
    }
    if (q > q0)
    {
        // Radial return in the deviatoric plane at fixed p
        sigma = (q0/q)*s - p*symmTensor::I;
        return true;
    }
    return false;
}


Foam::tmp<Foam::scalarField> Foam::bulkElastoPlasticLaw::E
(
    const scalarField& p
) const
{
    if (stiffness_ == stiffnessType::uniform)
    {
        return tmp<scalarField>::New(p.size(), E_);
    }

    // E = 3 rho_b p (1 - lambda)/((1 + lambda) rho_s Gamma), from M (eq 10)
    const scalar slope =
        3*rhoB_*(1 - lambda_)/((1 + lambda_)*rhoS_*Gamma_);

    return slope*max(p, pMin_);
}


void Foam::bulkElastoPlasticLaw::correctE
(
    volScalarField& E,
    const volSymmTensorField& sigma
) const
{
    E.primitiveFieldRef() = this->E(-tr(sigma.primitiveField())/3);

    volScalarField::Boundary& Eb = E.boundaryFieldRef();
    forAll(Eb, patchi)
    {
        if (Eb[patchi].size())
        {
            Eb[patchi] == this->E(-tr(sigma.boundaryField()[patchi])/3);
        }
    }
}


void Foam::bulkElastoPlasticLaw::report(Ostream& os) const
{
    os  << "Bulk solid at rest:" << nl
        << "    rhoB = " << rhoB_ << " kg/m3, lambda = " << lambda_
        << ", nu = lambda/(1 + lambda) = " << nu() << nl;

    if (stiffness_ == stiffnessType::compaction)
    {
        os  << "    stiffness from eq 10: E = "
            << 3*rhoB_*(1 - lambda_)/((1 + lambda_)*rhoS_*Gamma_)
            << " max(p, pMin), pMin = " << pMin_ << " Pa" << nl;
    }
    else
    {
        os  << "    stiffness uniform: E = " << E_ << " Pa" << nl;
    }

    if (plastic_)
    {
        os  << "    cone (eq 3): q0 = d0 + md p_e + p tan(phi_beta), d0 = "
            << d0_ << " Pa, md = " << md_ << ", tan(phi_beta) = "
            << tanPhiBeta_ << ", p_e/p = " << peRatio_ << nl;
    }
    else
    {
        os  << "    plasticity off: elastic" << nl;
    }
    os  << endl;
}


// ************************************************************************* //
